// SceneDesc: everything the .mi parser read.
#include "renderer/scene_desc.h"

namespace fbtrace::render {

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
