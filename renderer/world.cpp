// World: one render's scene flattened from the instance tree.
#include "renderer/world.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace fbtrace::render {
namespace {

using Kind = SceneDesc::Kind;

// State inherited down the instance tree.
struct Inherited {
    glm::dmat4 element_from_world[2] = {glm::dmat4(1.0), glm::dmat4(1.0)};
    std::vector<std::string> materials;
    bool material_list = false;
    std::optional<std::uint32_t> tag;
    bool visible = true;
    bool shadow = true;
};

class Flattener {
  public:
    Flattener(const SceneDesc& scene, World& world, const Limits& limits, Diagnostics& diags)
        : scene_(scene), world_(world), limits_(limits), diags_(diags) {
        for (std::size_t i = 0; i < scene.materials.size(); ++i)
            material_index_[scene.materials[i].name] = static_cast<int>(i);
    }

    // `depth`: the instgroups above this one on its path.
    void visit_group(const InstGroup& group, const Inherited& in, int depth) {
        if (full_) return;
        if (depth + 1 > limits_.max_instgroup_depth) {
            diags_.error(group.loc,
                         "instgroup \"" + group.name + "\" is nested " + std::to_string(depth + 1) +
                             " levels deep, more than the limit of " +
                             std::to_string(limits_.max_instgroup_depth) +
                             limits_.lowered(std::to_string(Limits{}.max_instgroup_depth)));
            full_ = true;  // one message, not one per path
            return;
        }
        for (std::size_t i = 0; i < group.members.size(); ++i) {
            const std::string& member = group.members[i];
            if (const auto* ref = scene_.find(member, Kind::kInstance))
                visit_instance(scene_.instances[ref->index], in, depth + 1);
            else if (const auto* g = scene_.find(member, Kind::kInstGroup))
                visit_group(scene_.instgroups[g->index], in, depth + 1);
            else
                diags_.error(group.member_locs.size() > i ? group.member_locs[i] : group.loc,
                             "instgroup \"" + group.name + "\": \"" + member +
                                 "\" is not an instance or instgroup");
        }
    }

    // `depth`: the instgroups above the instance.
    void visit_instance(const Instance& inst, const Inherited& parent, int depth) {
        if (inst.geometry_shader || full_) return;  // geometry shaders: warned about by the parser
        if (!room_for_one_more(inst)) return;
        Inherited in = parent;
        const glm::dmat4 motion = inst.motion_transform.value_or(inst.transform);
        in.element_from_world[0] = inst.transform * parent.element_from_world[0];
        in.element_from_world[1] = motion * parent.element_from_world[1];
        if (!inst.materials.empty()) {  // the nearest material wins (SCENE.md: inherited)
            in.materials = inst.materials;
            in.material_list = inst.material_list;
        }
        if (inst.tag) in.tag = inst.tag;
        if (inst.visible) in.visible = *inst.visible;
        if (inst.shadow) in.shadow = *inst.shadow;

        if (const auto* ref = scene_.find(inst.element, Kind::kObject)) {
            add_object(inst, static_cast<int>(ref->index), in);
        } else if (const auto* l = scene_.find(inst.element, Kind::kLight)) {
            add_light(inst, scene_.lights[l->index], in);
        } else if (const auto* c = scene_.find(inst.element, Kind::kCamera)) {
            cameras_.push_back({&inst, &scene_.cameras[c->index], in.element_from_world[0],
                                in.element_from_world[1]});
        } else if (const auto* g = scene_.find(inst.element, Kind::kInstGroup)) {
            visit_group(scene_.instgroups[g->index], in, depth);
        } else {
            diags_.error(inst.element_loc, "instance \"" + inst.name +
                                               "\" refers to undefined element \"" + inst.element +
                                               "\"");
        }
    }

    struct PlacedCamera {
        const Instance* instance;
        const Camera* camera;
        glm::dmat4 camera_from_world;
        glm::dmat4 camera_from_world_at_end;
    };
    const std::vector<PlacedCamera>& cameras() const { return cameras_; }
    /// Whether a limit stopped the flattening (reported): the tree is incomplete.
    bool stopped() const { return full_; }
    const std::map<std::string, std::vector<int>, std::less<>>& light_instances() const {
        return light_instances_;
    }

  private:
    // Instgroups that hold each other several times multiply: 40 lines of scene could place
    // 2^40 instances. The count stops at what the memory limit holds.
    bool room_for_one_more(const Instance& inst) {
        if (++placed_ <= limits_.max_instances()) return true;
        diags_.error(inst.loc, "the instance tree places more than " +
                                   std::to_string(limits_.max_instances()) +
                                   " instances, more than " + readable_bytes(limits_.memory) +
                                   " (" + limits_.memory_source +
                                   ") holds at about 1 KiB each; instgroups that hold each other "
                                   "several times multiply their instances");
        full_ = true;
        return false;
    }

    int resolve_material(const std::string& name, const SourceLoc& loc) {
        auto it = material_index_.find(name);
        if (it != material_index_.end()) return it->second;
        diags_.error(loc, "undefined material \"" + name + "\"");
        return world_.default_material;
    }

    void add_object(const Instance& inst, int object, const Inherited& in) {
        const Object& obj = scene_.objects[static_cast<std::size_t>(object)];
        WorldInstance w;
        w.object = object;
        w.name = inst.name;
        w.world_from_object[0] = glm::inverse(in.element_from_world[0]);
        w.world_from_object[1] = glm::inverse(in.element_from_world[1]);
        w.moving = in.element_from_world[0] != in.element_from_world[1];
        w.label = obj.tag ? *obj.tag : in.tag.value_or(0u);
        for (const std::string& m : in.materials)
            w.materials.push_back(resolve_material(m, inst.material_loc));
        if (w.materials.empty()) w.materials.push_back(world_.default_material);
        w.visible = obj.visible && in.visible;
        w.shadow = obj.shadow && in.shadow;
        world_.instances.push_back(std::move(w));
    }

    void add_light(const Instance& inst, const Light& light, const Inherited& in) {
        const glm::dmat4 world_from_light = glm::inverse(in.element_from_world[0]);
        WorldLight w;
        w.type = light.type;
        w.color = light.color;
        w.position = glm::vec3(world_from_light * glm::dvec4(glm::dvec3(light.origin), 1.0));
        const glm::dvec3 d = glm::dmat3(world_from_light) * glm::dvec3(light.direction);
        const double len = glm::length(d);
        w.direction = len > 0 ? glm::vec3(d / len) : glm::vec3(0.0f, 0.0f, -1.0f);
        w.spread = light.spread;
        w.cone = light.cone;
        w.shadow = light.shadow;
        w.factor = light.factor;
        light_instances_[inst.name].push_back(static_cast<int>(world_.lights.size()));
        world_.lights.push_back(w);
    }

    const SceneDesc& scene_;
    World& world_;
    const Limits& limits_;
    Diagnostics& diags_;
    std::uint64_t placed_ = 0;  // instances visited
    bool full_ = false;         // a limit was reached (reported): visit nothing more
    std::map<std::string, int, std::less<>> material_index_;
    std::vector<PlacedCamera> cameras_;
    std::map<std::string, std::vector<int>, std::less<>> light_instances_;
};

// The rendered tree from the render statement's root: an instgroup or an instance. False
// (reported) when the root is neither.
bool flatten_root(const SceneDesc& scene, const RenderStatement& render, Flattener& flat,
                  Diagnostics& diags) {
    Inherited root;
    if (const auto* g = scene.find(render.root, Kind::kInstGroup)) {
        flat.visit_group(scene.instgroups[g->index], root, 0);
    } else if (const auto* i = scene.find(render.root, Kind::kInstance)) {
        flat.visit_instance(scene.instances[i->index], root, 0);
    } else {
        diags.error(render.arg_locs[0],
                    "render: \"" + render.root + "\" is not an instgroup or instance");
        return false;
    }
    return true;
}

// The camera instance: it must be placed by the rendered tree (SCENE.md, mental ray).
// Nullptr (reported) when it is not.
const Flattener::PlacedCamera* placed_camera(const SceneDesc& scene, const RenderStatement& render,
                                             const Flattener& flat, Diagnostics& diags) {
    const auto* cam_inst = scene.find(render.camera_instance, Kind::kInstance);
    if (!cam_inst) {
        const bool is_camera = scene.find(render.camera_instance, Kind::kCamera) != nullptr;
        diags.error(render.arg_locs[1], is_camera ? "render: \"" + render.camera_instance +
                                                        "\" is a camera, not an instance of one"
                                                  : "render: undefined camera instance \"" +
                                                        render.camera_instance + "\"");
        return nullptr;
    }
    const Instance& ci = scene.instances[cam_inst->index];
    const auto placed = std::find_if(flat.cameras().begin(), flat.cameras().end(),
                                     [&](const auto& c) { return c.instance == &ci; });
    if (placed != flat.cameras().end()) return &*placed;
    if (!scene.find(ci.element, Kind::kCamera))
        diags.error(render.arg_locs[1],
                    "render: instance \"" + ci.name + "\" does not hold a camera");
    else
        diags.error(render.arg_locs[1], "render: camera instance \"" + ci.name +
                                            "\" is not in the instance tree of \"" + render.root +
                                            "\"");
    return nullptr;
}

// The world's camera from where the tree placed it.
void place_camera(const Flattener::PlacedCamera& placed, World& world) {
    world.camera.desc = placed.camera;
    world.camera.world_from_camera = glm::inverse(placed.camera_from_world);
    // A camera moves as objects do: only with motion on, between the composed matrices at the
    // two ends of the interval.
    world.camera.moving =
        world.motion && placed.camera_from_world != placed.camera_from_world_at_end;
    world.camera.world_from_camera_at_end = world.camera.moving
                                                ? glm::inverse(placed.camera_from_world_at_end)
                                                : world.camera.world_from_camera;
    world.camera.width = placed.camera->width;
    world.camera.height = placed.camera->height;
}

// The scene's materials in scene order, with the light instances each one names.
void add_materials(const SceneDesc& scene, const Flattener& flat, World& world,
                   Diagnostics& diags) {
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
        const Material& m = scene.materials[i];
        WorldMaterial& w = world.materials[i];
        w.model = m.model;
        w.ambient = m.ambience * m.ambient;
        w.diffuse = m.diffuse;
        w.specular = m.specular;
        w.exponent = m.exponent;
        w.all_lights = !m.has_lights;
        for (std::size_t l = 0; l < m.lights.size(); ++l) {
            auto it = flat.light_instances().find(m.lights[l]);
            if (it == flat.light_instances().end()) {
                diags.error(m.light_locs.size() > l ? m.light_locs[l] : m.loc,
                            "material \"" + m.name + "\": \"" + m.lights[l] +
                                "\" is not a light instance of this render");
                continue;
            }
            w.lights.insert(w.lights.end(), it->second.begin(), it->second.end());
        }
        for (int b = 0; b < fb::kUserBufferCount; ++b)
            for (std::size_t c = 0; c < std::min<std::size_t>(4, m.fb[b].size()); ++c)
                w.fb[b][c] = m.fb[b][c];
    }
}

}  // namespace

std::optional<World> World::build(const SceneDesc& scene, const RenderStatement& render,
                                  Diagnostics& diags, const Limits& limits) {
    World world;
    world.scene = &scene;
    const int errors_before = diags.error_count();

    const auto* opt = scene.find(render.options, Kind::kOptions);
    if (!opt) {
        diags.error(render.arg_locs[2], "render: undefined options \"" + render.options + "\"");
        return std::nullopt;
    }
    world.options = &scene.options[opt->index];

    // Materials in scene order, then the neutral grey Lambert for anything without one.
    world.materials.resize(scene.materials.size() + 1);
    world.default_material = static_cast<int>(scene.materials.size());

    Flattener flat(scene, world, limits, diags);
    if (!flatten_root(scene, render, flat, diags) || flat.stopped()) return std::nullopt;
    const Flattener::PlacedCamera* placed = placed_camera(scene, render, flat, diags);
    if (!placed) return std::nullopt;
    world.motion = world.options->motion;
    place_camera(*placed, world);
    add_materials(scene, flat, world, diags);

    if (diags.error_count() > errors_before) return std::nullopt;
    return world;
}

int World::material_of(const WorldInstance& inst, std::uint32_t prim) const {
    const Object& obj = scene->objects[static_cast<std::size_t>(inst.object)];
    if (prim >= obj.mesh.materials.size()) return inst.materials[0];
    const std::int32_t slot = obj.mesh.materials[prim];
    if (slot >= 0)
        return static_cast<std::size_t>(slot) < inst.materials.size()
                   ? inst.materials[static_cast<std::size_t>(slot)]
                   : inst.materials[0];
    if (slot == Mesh::kInstanceMaterial) return inst.materials[0];
    return Mesh::kNamedMaterialBase - slot;
}

}  // namespace fbtrace::render
