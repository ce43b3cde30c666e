// SceneDesc: everything the .mi parser read.
#include "renderer/scene_desc.h"

namespace fbtrace::render {

void drop_unused_vertex_data(Mesh& mesh, const MeshNeeds& needs) {
    // Swapping with an empty vector returns the memory (clear() keeps the capacity).
    if (!needs.normals) std::vector<glm::vec3>().swap(mesh.normals);
    if (!needs.uvs) std::vector<glm::vec2>().swap(mesh.uvs);
    if (!needs.motion) std::vector<glm::vec3>().swap(mesh.motion);
}

const SceneDesc::Ref* SceneDesc::find(std::string_view name, Kind kind) const {
    auto [lo, hi] = names.equal_range(name);
    for (auto it = lo; it != hi; ++it)
        if (it->second.kind == kind) return &it->second;
    return nullptr;
}

const SceneDesc::Ref* SceneDesc::find_any(std::string_view name) const {
    auto it = names.find(name);
    return it == names.end() ? nullptr : &it->second;
}

}  // namespace fbtrace::render
