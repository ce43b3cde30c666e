// World: one render's scene flattened from the instance tree — placed objects, lights,
// materials and the camera — with every reference resolved. Embree-free.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "framebuffers/base/diagnostics.h"
#include "renderer/limits.h"
#include "renderer/scene_desc.h"

namespace fbtrace::render {

/// A material ready for shading.
struct WorldMaterial {
    ShaderModel model = ShaderModel::kLambert;
    glm::vec3 ambient{0.0f};  // ambience × ambient
    glm::vec3 diffuse{0.5f};
    glm::vec3 specular{0.0f};
    float exponent = 1.0f;
    std::vector<int> lights;  // indices into World::lights; all lights when all_lights
    bool all_lights = true;
    std::array<std::array<float, 4>, fb::kUserBufferCount> fb{};  // "fbN" constants
};

/// A light in world space.
struct WorldLight {
    LightType type = LightType::kPoint;
    glm::vec3 color{1.0f};
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, 0.0f, -1.0f};  // where the light shines (spot axis, infinite)
    float spread = 0.0f;
    float cone = 0.0f;
    bool shadow = false;
    float factor = 0.0f;
};

/// An object placed in the world: one leaf of the instance tree.
struct WorldInstance {
    int object = -1;                  // index into SceneDesc::objects
    std::string name;                 // the innermost instance's name
    glm::dmat4 world_from_object[2];  // at time 0 and at the end of the motion interval
    bool moving = false;              // the two differ
    std::uint32_t label = 0;          // object tag, else the nearest instance tag
    /// Material per slot: slot 0 = the instance's material (or its list's first);
    /// tagged objects index this list with their polygon labels.
    std::vector<int> materials;
    bool visible = true;
    bool shadow = true;
};

/// The camera placed in the world.
struct WorldCamera {
    glm::dmat4 world_from_camera{1.0};  // at time 0: what output shaders see
    /// At the end of the motion interval; equal to world_from_camera unless `moving`.
    glm::dmat4 world_from_camera_at_end{1.0};
    bool moving = false;  // motion on and the camera instance's motion transform moves it
    const Camera* desc = nullptr;
    int width = 0;
    int height = 0;
};

/// Everything one `render` statement needs.
struct World {
    const SceneDesc* scene = nullptr;
    const Options* options = nullptr;
    WorldCamera camera;
    std::vector<WorldInstance> instances;
    std::vector<WorldLight> lights;
    std::vector<WorldMaterial> materials;  // SceneDesc::materials order, then the default
    int default_material = 0;
    bool motion = false;  // options motion on and something moves

    /// Flattens the instance tree of `render`. Errors (a camera that is not placed, a cycle
    /// in the instance tree) go to `diags`; nullopt if any.
    /// `limits` bound the instgroup nesting and the instances placed.
    static std::optional<World> build(const SceneDesc& scene, const RenderStatement& render,
                                      Diagnostics& diags, const Limits& limits = Limits{});

    /// The material of triangle `prim` of instance `inst`.
    int material_of(const WorldInstance& inst, std::uint32_t prim) const;
};

}  // namespace fbtrace::render
