// RayTracer: the Embree scene of a World and the packet kernel (the only Embree include).
#include "renderer/ray_tracer.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "framebuffers/pixel_filter.h"
#include "renderer/shading.h"

namespace fbtrace::render {
namespace {

constexpr int kPacket = 16;
constexpr unsigned kMaskCamera = 1u;
constexpr unsigned kMaskShadow = 2u;

// Per placed object: what shading needs, in float.
struct InstanceData {
    const Mesh* mesh = nullptr;
    glm::mat4 world_from_object[2];
    glm::mat3 normal_from_object[2];  // inverse transpose of the linear parts
    bool moving = false;
    bool vertex_motion = false;
    std::uint32_t label = 0;
    std::uint32_t id = 0;  // instance number + 1 for the `instance` content
};

inline glm::vec3 bary(const std::vector<glm::vec3>& v, const glm::uvec3& tri, float u, float w) {
    return (1.0f - u - w) * v[tri.x] + u * v[tri.y] + w * v[tri.z];
}

float max_abs(const glm::vec3& v) {
    return std::max(std::fabs(v.x), std::max(std::fabs(v.y), std::fabs(v.z)));
}

void error_callback(void* user, RTCError code, const char* message) {
    auto* errors = static_cast<std::string*>(user);
    if (!errors->empty()) *errors += "; ";
    *errors += "Embree error " + std::to_string(static_cast<int>(code)) + ": " +
               (message ? message : "unknown");
}

// Rejects hits on the face the options exclude (`face front|back`); shadow rays are not
// filtered (Embree calls only the intersect filter here).
void face_filter(const RTCFilterFunctionNArguments* args) {
    const Face face = *static_cast<const Face*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const float d = RTCRayN_dir_x(args->ray, args->N, i) * RTCHitN_Ng_x(args->hit, args->N, i) +
                        RTCRayN_dir_y(args->ray, args->N, i) * RTCHitN_Ng_y(args->hit, args->N, i) +
                        RTCRayN_dir_z(args->ray, args->N, i) * RTCHitN_Ng_z(args->hit, args->N, i);
        const bool front = d < 0.0f;
        if ((face == Face::kFront && !front) || (face == Face::kBack && front)) args->valid[i] = 0;
    }
}

// A traced packet's surfaces, lane by lane (structure of arrays, so that orienting the normals
// vectorises): whether the lane hit, its instance, and its world-space geometric and shading
// normals.
struct PacketSurface {
    alignas(64) float hit[kPacket];  // 1 for a hit; 0 for a miss or a lane past the requests
    alignas(64) float geometric_x[kPacket], geometric_y[kPacket], geometric_z[kPacket];
    alignas(64) float shading_x[kPacket], shading_y[kPacket], shading_z[kPacket];
    const InstanceData* instance[kPacket];
};

// What shading keeps per hit lane across the shadow packets.
struct ShadingLane {
    int material;
    glm::vec3 position, geometric_normal, shading_normal, to_eye;
    float offset;  // how far shadow rays start off the surface
    glm::vec3 diffuse, specular;
    float shadow_lit, shadow_total;  // lit and total light cosines (the shadow content)
};
using ShadingLanes = std::array<ShadingLane, kPacket>;

// One user buffer's value for one sample: float components, or an integer for integer types.
struct UserValue {
    float components[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    std::uint32_t integer = 0;
};

// Camera rays for `requests[0, n)`; lanes past n repeat the last request, inactive, so every
// lane holds a sane ray.
void aim_camera_rays(const SampleRequest* requests, int n, const CameraModel& camera,
                     RTCRayHit16& rh, int* valid) {
    const float tnear = camera.clip_near();
    const float tfar = camera.clip_far();
    for (int i = 0; i < kPacket; ++i) {
        const SampleRequest& request = requests[i < n ? i : n - 1];
        valid[i] = i < n ? -1 : 0;
        glm::vec3 origin, direction;
        camera.ray(request.x, request.y, request.time, origin, direction);
        rh.ray.org_x[i] = origin.x;
        rh.ray.org_y[i] = origin.y;
        rh.ray.org_z[i] = origin.z;
        rh.ray.dir_x[i] = direction.x;
        rh.ray.dir_y[i] = direction.y;
        rh.ray.dir_z[i] = direction.z;
        rh.ray.tnear[i] = tnear;
        rh.ray.tfar[i] = tfar;
        rh.ray.time[i] = request.time;
        rh.ray.mask[i] = kMaskCamera;
        rh.ray.id[i] = static_cast<unsigned>(i);
        rh.ray.flags[i] = 0;
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
}

// Stage 1, per lane: world-space geometric and (interpolated) shading normals, unnormalised.
void world_normals(int n, const RTCRayHit16& rh, const std::vector<InstanceData>& instances,
                   bool need_shading_normal, PacketSurface& surface) {
    for (int i = 0; i < kPacket; ++i) {
        const unsigned id = rh.hit.instID[0][i];
        const bool lane_hit = i < n && id != RTC_INVALID_GEOMETRY_ID;
        surface.hit[i] = lane_hit ? 1.0f : 0.0f;
        surface.instance[i] = lane_hit ? &instances[id] : nullptr;
        if (!lane_hit) {
            surface.geometric_x[i] = surface.geometric_y[i] = surface.geometric_z[i] = 0.0f;
            surface.shading_x[i] = surface.shading_y[i] = surface.shading_z[i] = 0.0f;
            continue;
        }
        const InstanceData& inst = instances[id];
        glm::mat3 moving;
        if (inst.moving) {
            const float t = rh.ray.time[i];
            moving = inst.normal_from_object[0] * (1.0f - t) + inst.normal_from_object[1] * t;
        }
        const glm::mat3& normal_from_object = inst.moving ? moving : inst.normal_from_object[0];
        const glm::vec3 geometric =
            normal_from_object * glm::vec3(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]);
        surface.geometric_x[i] = geometric.x;
        surface.geometric_y[i] = geometric.y;
        surface.geometric_z[i] = geometric.z;
        glm::vec3 shading = geometric;
        if (need_shading_normal && !inst.mesh->normals.empty()) {
            const glm::uvec3 tri = inst.mesh->triangles[rh.hit.primID[i]];
            const glm::vec3 interpolated =
                normal_from_object * bary(inst.mesh->normals, tri, rh.hit.u[i], rh.hit.v[i]);
            // A null or non-finite interpolated normal falls back to the geometric one.
            const float length2 = glm::dot(interpolated, interpolated);
            if (length2 > 0.0f && length2 < INFINITY) shading = interpolated;
        }
        surface.shading_x[i] = shading.x;
        surface.shading_y[i] = shading.y;
        surface.shading_z[i] = shading.z;
    }
}

// Stage 2, arithmetic only so the compiler can vectorise it: normalise both normals, turn the
// geometric one to face the ray and the shading one to its side. Misses stay null.
void orient_normals(const RTCRayHit16& rh, PacketSurface& s) {
    for (int i = 0; i < kPacket; ++i) {
        const float facing = s.geometric_x[i] * rh.ray.dir_x[i] +
                             s.geometric_y[i] * rh.ray.dir_y[i] +
                             s.geometric_z[i] * rh.ray.dir_z[i];
        const float geometric2 =
            std::max(s.geometric_x[i] * s.geometric_x[i] + s.geometric_y[i] * s.geometric_y[i] +
                         s.geometric_z[i] * s.geometric_z[i],
                     1e-30f);
        const float geometric_inverse = 1.0f / std::sqrt(geometric2);
        // facing = 0 grazes: either side will do.
        const float geometric_scale = std::copysign(geometric_inverse, -facing);
        s.geometric_x[i] *= geometric_scale;
        s.geometric_y[i] *= geometric_scale;
        s.geometric_z[i] *= geometric_scale;
        const float shading2 =
            std::max(s.shading_x[i] * s.shading_x[i] + s.shading_y[i] * s.shading_y[i] +
                         s.shading_z[i] * s.shading_z[i],
                     1e-30f);
        const float shading_inverse = 1.0f / std::sqrt(shading2);
        const float side = s.shading_x[i] * s.geometric_x[i] + s.shading_y[i] * s.geometric_y[i] +
                           s.shading_z[i] * s.geometric_z[i];
        const float shading_scale = std::copysign(shading_inverse, side);
        s.shading_x[i] *= shading_scale;
        s.shading_y[i] *= shading_scale;
        s.shading_z[i] *= shading_scale;
    }
}

// Whether a hit on `inst` can move over the motion interval, as the camera sees it.
bool moves(const InstanceData* inst, const CameraModel& camera) {
    return inst && (inst->moving || inst->vertex_motion || camera.moving());
}

// Lane `i`'s hit point on `inst` at the start and at the end of the motion interval, world
// space: the instance's two placements, and the vertices' motion vectors at the end.
struct PointMotion {
    glm::vec3 start, end;
};
PointMotion point_motion(const InstanceData& inst, const RTCRayHit16& rh, int i) {
    const Mesh& mesh = *inst.mesh;
    const glm::uvec3 tri = mesh.triangles[rh.hit.primID[i]];
    const float u = rh.hit.u[i], v = rh.hit.v[i];
    const glm::vec3 start = bary(mesh.positions, tri, u, v);
    const glm::vec3 moved = inst.vertex_motion ? start + bary(mesh.motion, tri, u, v) : start;
    return {glm::vec3(inst.world_from_object[0] * glm::vec4(start, 1.0f)),
            glm::vec3(inst.world_from_object[1] * glm::vec4(moved, 1.0f))};
}

// The motion vector of lane `i`'s hit on `inst` (null if nothing moves). With a moving
// camera, m is the motion relative to the camera, in the world space of the camera at time 0
// (docs/semantics.md).
glm::vec3 motion_vector(const InstanceData* inst, const RTCRayHit16& rh, int i,
                        const CameraModel& camera) {
    if (!moves(inst, camera)) return glm::vec3(0.0f);
    const PointMotion p = point_motion(*inst, rh, i);
    const glm::vec3 end = camera.moving() ? camera.relative_to_start(p.end) : p.end;
    return end - p.start;
}

// The raster motion of lane `i`'s hit on `inst` over the motion interval, in pixels (x right,
// y up): where the camera at the interval's end sees the point then, less where the camera at
// its start sees it then. 0 if nothing moves, or if either end is out of a perspective
// camera's sight.
glm::vec2 raster_motion(const InstanceData* inst, const RTCRayHit16& rh, int i,
                        const CameraModel& camera) {
    if (!moves(inst, camera)) return glm::vec2(0.0f);
    const PointMotion p = point_motion(*inst, rh, i);
    glm::vec2 from, to;
    if (!camera.raster(p.start, false, from) || !camera.raster(p.end, true, to))
        return glm::vec2(0.0f);
    return to - from;
}

}  // namespace

struct RayTracer::Impl {
    const World* world = nullptr;
    fb::SampleChannels ch;
    fb::UserBufferDecls user;
    bool lighting = false;       // lit colour or a lighting-dependent user buffer
    bool need_surface = false;   // position, view and offsets (lighting, P content)
    bool need_material = false;  // the hit's material (lighting, material contents)
    bool need_shading_normal = false;
    bool need_positions = true;  // sample positions, for filters wider than a pixel
    bool shadows = true;
    std::array<fb::UserContent, fb::kUserBufferCount> content{};
    std::vector<InstanceData> instances;
    std::vector<std::vector<std::uint8_t>> material_lights;  // [material][light]
    Face face = Face::kBoth;
    std::string errors;
    RTCDevice device = nullptr;
    RTCScene top = nullptr;
    std::vector<RTCScene> object_scenes;
    std::vector<int> active_user_;  // planned user buffers

    ~Impl() {
        if (top) rtcReleaseScene(top);
        for (RTCScene s : object_scenes)
            if (s) rtcReleaseScene(s);
        if (device) rtcReleaseDevice(device);
    }

    bool build(Diagnostics& diags);
    void trace_packet(const SampleRequest* req, int n, const CameraModel& camera,
                      fb::SampleBlock& block, TraceCounters& counters) const;

  private:
    bool create_device(Diagnostics& diags);
    void build_object_scenes();
    RTCScene object_scene(const Mesh& mesh, bool two_steps);
    void build_instances();
    void listen_to_lights();

    // Stage 3 of a packet: the columns every plan may ask for.
    void write_geometry(const SampleRequest* req, int n, const RTCRayHit16& rh,
                        const PacketSurface& surface, const CameraModel& camera,
                        fb::SampleBlock& block) const;
    // Materials, lights, colour and user buffers of a traced packet.
    void shade_packet(const SampleRequest* req, int n, const RTCRayHit16& rh,
                      const PacketSurface& surface, const CameraModel& camera,
                      fb::SampleBlock& block, TraceCounters& counters) const;
    void start_lanes(int n, const RTCRayHit16& rh, const PacketSurface& surface,
                     ShadingLanes& lanes) const;
    void light_lanes(std::size_t light_index, const SampleRequest* req, int n,
                     const PacketSurface& surface, ShadingLanes& lanes,
                     TraceCounters& counters) const;
    int aim_shadow_rays(std::size_t light_index, const SampleRequest* req, int n,
                        const PacketSurface& surface, ShadingLanes& lanes, RTCRay16& shadow_rays,
                        int* shadow_valid, std::array<LightSample, kPacket>& light_samples) const;
    void clear_user_buffers(std::uint32_t slot, fb::SampleBlock& block) const;
    void write_shading(int i, const SampleRequest& request, const RTCRayHit16& rh,
                       const ShadingLane& lane, const CameraModel& camera,
                       fb::SampleBlock& block) const;
    UserValue user_value(int buffer, int i, const SampleRequest& request, const RTCRayHit16& rh,
                         const WorldMaterial& mat, const ShadingLane& lane,
                         const CameraModel& camera) const;
};

bool RayTracer::Impl::build(Diagnostics& diags) {
    if (!create_device(diags)) return false;
    build_object_scenes();
    build_instances();
    listen_to_lights();
    if (!errors.empty()) {
        diags.error({}, errors);
        return false;
    }
    return true;
}

bool RayTracer::Impl::create_device(Diagnostics& diags) {
    // FBTRACE_EMBREE_CONFIG is appended to Embree's device configuration ("isa=avx2" pins the
    // kernels, so machines with other vector units trace the same hits: the golden tests).
    std::string config = "verbose=0";
    const char* extra = std::getenv("FBTRACE_EMBREE_CONFIG");
    if (extra && *extra) config += std::string(",") + extra;
    device = rtcNewDevice(config.c_str());
    if (!device) {
        diags.error({}, "cannot create the Embree device with configuration \"" + config +
                            "\" (error " +
                            std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
        return false;
    }
    rtcSetDeviceErrorFunction(device, error_callback, &errors);
    return true;
}

// One bottom-level scene per object that some instance uses and that has triangles.
void RayTracer::Impl::build_object_scenes() {
    const SceneDesc& scene = *world->scene;
    object_scenes.assign(scene.objects.size(), nullptr);
    std::vector<bool> used(scene.objects.size(), false);
    for (const WorldInstance& wi : world->instances)
        used[static_cast<std::size_t>(wi.object)] = true;
    for (std::size_t o = 0; o < scene.objects.size(); ++o) {
        const Mesh& mesh = scene.objects[o].mesh;
        if (!used[o] || mesh.triangles.empty()) continue;
        object_scenes[o] = object_scene(mesh, world->motion && !mesh.motion.empty());
    }
}

// The mesh as one triangle geometry; `two_steps`: its vertices move (time steps 0 and 1).
RTCScene RayTracer::Impl::object_scene(const Mesh& mesh, bool two_steps) {
    RTCScene s = rtcNewScene(device);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryTimeStepCount(g, two_steps ? 2 : 1);
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float) && sizeof(glm::uvec3) == 12);
    // Embree reads the mesh's own arrays when they have room for its 16-byte load of the last
    // element (the loaders reserve it): the vertex data is not copied again.
    const bool share_positions = mesh.positions.capacity() > mesh.positions.size();
    if (share_positions)
        rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                   mesh.positions.data(), 0, sizeof(glm::vec3),
                                   mesh.positions.size());
    for (unsigned step = share_positions ? 1u : 0u; step < (two_steps ? 2u : 1u); ++step) {
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, step,
                                                              RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                              mesh.positions.size()));
        if (!v) break;
        for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
            glm::vec3 p = mesh.positions[i];
            if (step == 1) p += mesh.motion[i];
            v[3 * i] = p.x;
            v[3 * i + 1] = p.y;
            v[3 * i + 2] = p.z;
        }
    }
    if (mesh.triangles.capacity() > mesh.triangles.size()) {
        rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                   mesh.triangles.data(), 0, sizeof(glm::uvec3),
                                   mesh.triangles.size());
    } else if (auto* idx = static_cast<unsigned*>(
                   rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                           3 * sizeof(unsigned), mesh.triangles.size()))) {
        for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
            idx[3 * t] = mesh.triangles[t].x;
            idx[3 * t + 1] = mesh.triangles[t].y;
            idx[3 * t + 2] = mesh.triangles[t].z;
        }
    }
    if (face != Face::kBoth) {
        rtcSetGeometryUserData(g, &face);
        rtcSetGeometryIntersectFilterFunction(g, face_filter);
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(s, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(s);
    return s;
}

// What shading needs of each placed object, and the top-level scene of their instances.
void RayTracer::Impl::build_instances() {
    const SceneDesc& scene = *world->scene;
    top = rtcNewScene(device);
    instances.resize(world->instances.size());
    for (std::size_t i = 0; i < world->instances.size(); ++i) {
        const WorldInstance& wi = world->instances[i];
        InstanceData& d = instances[i];
        const Mesh& mesh = scene.objects[static_cast<std::size_t>(wi.object)].mesh;
        d.mesh = &mesh;
        d.moving = world->motion && wi.moving;
        d.vertex_motion = world->motion && !mesh.motion.empty();
        d.label = wi.label;
        d.id = static_cast<std::uint32_t>(i + 1);
        for (int s = 0; s < 2; ++s) {
            const glm::dmat4& m = wi.world_from_object[d.moving ? s : 0];
            d.world_from_object[s] = glm::mat4(m);
            d.normal_from_object[s] = glm::mat3(glm::transpose(glm::inverse(glm::dmat3(m))));
        }
        RTCScene s = object_scenes[static_cast<std::size_t>(wi.object)];
        if (!s) continue;
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(g, s);
        rtcSetGeometryTimeStepCount(g, d.moving ? 2 : 1);
        for (unsigned step = 0; step < (d.moving ? 2u : 1u); ++step) {
            const glm::dmat4& m = wi.world_from_object[step];
            float xfm[12];
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 3; ++r)
                    xfm[3 * c + r] = static_cast<float>(m[c][r]);
            rtcSetGeometryTransform(g, step, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
        }
        rtcSetGeometryMask(g, (wi.visible ? kMaskCamera : 0u) | (wi.shadow ? kMaskShadow : 0u));
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(top, g, static_cast<unsigned>(i));
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(top);
}

// Which lights each material listens to.
void RayTracer::Impl::listen_to_lights() {
    material_lights.resize(world->materials.size());
    for (std::size_t m = 0; m < world->materials.size(); ++m) {
        const WorldMaterial& wm = world->materials[m];
        material_lights[m].assign(world->lights.size(), wm.all_lights ? 1 : 0);
        for (int l : wm.lights)
            material_lights[m][static_cast<std::size_t>(l)] = 1;
    }
}

void RayTracer::Impl::trace_packet(const SampleRequest* req, int n, const CameraModel& camera,
                                   fb::SampleBlock& block, TraceCounters& counters) const {
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[kPacket];
    aim_camera_rays(req, n, camera, rh, valid);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, top, &ctx, &rh);
    counters.primary += static_cast<std::uint64_t>(n);

    PacketSurface surface;
    world_normals(n, rh, instances, need_shading_normal, surface);
    orient_normals(rh, surface);
    write_geometry(req, n, rh, surface, camera, block);
    if (!need_material && !need_surface && active_user_.empty()) return;
    shade_packet(req, n, rh, surface, camera, block, counters);
}

void RayTracer::Impl::write_geometry(const SampleRequest* req, int n, const RTCRayHit16& rh,
                                     const PacketSurface& surface, const CameraModel& camera,
                                     fb::SampleBlock& block) const {
    const bool kept = block.channels().kept;  // --keep-samples: positions and times too
    for (int i = 0; i < n; ++i) {
        const std::uint32_t slot = req[i].slot;
        if (need_positions || kept) {
            block.x(slot) = req[i].x;
            block.y(slot) = req[i].y;
        }
        if (kept) block.time(slot) = req[i].time;
        float* rgba = block.rgba(slot);
        rgba[0] = rgba[1] = rgba[2] = 0.0f;
        rgba[3] = surface.hit[i];
        if (ch.z) block.z(slot) = surface.hit[i] != 0.0f ? rh.ray.tfar[i] : 0.0f;
        if (ch.n) {
            float* normal = block.n(slot);
            normal[0] = surface.shading_x[i];
            normal[1] = surface.shading_y[i];
            normal[2] = surface.shading_z[i];
        }
        if (ch.tag) block.tag(slot) = surface.instance[i] ? surface.instance[i]->label : 0u;
        // Cryptomatte ids: the placed instance's and the material's number + 1 (Plan::crypto).
        if (ch.instance)
            block.label(fb::BufferId::kCryptoObject, slot) =
                surface.instance[i] ? rh.hit.instID[0][i] + 1 : 0u;
        if (ch.material)
            block.label(fb::BufferId::kCryptoMaterial, slot) =
                surface.instance[i]
                    ? static_cast<std::uint32_t>(world->material_of(
                          world->instances[rh.hit.instID[0][i]], rh.hit.primID[i])) +
                          1
                    : 0u;
        if (ch.m) {
            const glm::vec3 motion = motion_vector(surface.instance[i], rh, i, camera);
            float* out = block.m(slot);
            out[0] = motion.x, out[1] = motion.y, out[2] = motion.z;
        }
    }
}

void RayTracer::Impl::shade_packet(const SampleRequest* req, int n, const RTCRayHit16& rh,
                                   const PacketSurface& surface, const CameraModel& camera,
                                   fb::SampleBlock& block, TraceCounters& counters) const {
    ShadingLanes lanes;
    start_lanes(n, rh, surface, lanes);
    // Direct lighting: one shadow packet per light.
    if (lighting)
        for (std::size_t light = 0; light < world->lights.size(); ++light)
            light_lanes(light, req, n, surface, lanes, counters);
    for (int i = 0; i < n; ++i) {
        if (surface.hit[i] == 0.0f)
            clear_user_buffers(req[i].slot, block);
        else
            write_shading(i, req[i], rh, lanes[i], camera, block);
    }
}

// Per hit lane: material, surface point, normals, direction to the eye and the shadow-ray
// offset; no light yet.
void RayTracer::Impl::start_lanes(int n, const RTCRayHit16& rh, const PacketSurface& surface,
                                  ShadingLanes& lanes) const {
    const World& w = *world;
    for (int i = 0; i < n; ++i) {
        ShadingLane& lane = lanes[i];
        lane.material = 0;
        if (surface.hit[i] == 0.0f) continue;
        const unsigned id = rh.hit.instID[0][i];
        lane.geometric_normal =
            glm::vec3(surface.geometric_x[i], surface.geometric_y[i], surface.geometric_z[i]);
        lane.shading_normal =
            glm::vec3(surface.shading_x[i], surface.shading_y[i], surface.shading_z[i]);
        if (need_material) lane.material = w.material_of(w.instances[id], rh.hit.primID[i]);
        if (need_surface) {
            const glm::vec3 org(rh.ray.org_x[i], rh.ray.org_y[i], rh.ray.org_z[i]);
            const glm::vec3 dir(rh.ray.dir_x[i], rh.ray.dir_y[i], rh.ray.dir_z[i]);
            const float t = rh.ray.tfar[i];
            lane.position = org + t * dir;
            lane.to_eye = -dir * (1.0f / std::sqrt(glm::dot(dir, dir)));
            lane.offset = 4e-6f * std::max(max_abs(lane.position), t * max_abs(dir)) + 1e-30f;
        }
        lane.diffuse = glm::vec3(0.0f);
        lane.specular = glm::vec3(0.0f);
        lane.shadow_lit = 0.0f;
        lane.shadow_total = 0.0f;
    }
}

// One light over the packet: lanes it reaches unshadowed take its light at once, the others
// after one occlusion query of their shadow rays.
void RayTracer::Impl::light_lanes(std::size_t light_index, const SampleRequest* req, int n,
                                  const PacketSurface& surface, ShadingLanes& lanes,
                                  TraceCounters& counters) const {
    const WorldLight& light = world->lights[light_index];
    alignas(64) RTCRay16 shadow_rays;
    alignas(64) int shadow_valid[kPacket];
    std::array<LightSample, kPacket> light_samples;
    const int active = aim_shadow_rays(light_index, req, n, surface, lanes, shadow_rays,
                                       shadow_valid, light_samples);
    if (active == 0) return;
    // Embree 3.13's coherent occlusion kernel was seen to loop forever on such packets; the
    // incoherent one is used for shadow rays.
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    rtcOccluded16(shadow_valid, top, &ctx, &shadow_rays);
    counters.shadow += static_cast<std::uint64_t>(active);
    for (int i = 0; i < kPacket; ++i) {
        if (!shadow_valid[i]) continue;
        ShadingLane& lane = lanes[i];
        const bool occluded = shadow_rays.tfar[i] == -std::numeric_limits<float>::infinity();
        const float visibility = occluded ? light.factor : 1.0f;
        add_light(world->materials[static_cast<std::size_t>(lane.material)], light_samples[i],
                  visibility, lane.shading_normal, lane.to_eye, lane.diffuse, lane.specular);
        lane.shadow_lit += visibility * light_samples[i].cosine;
    }
}

// Samples the light for each hit lane whose material listens to it; lanes that need no
// shadow test are lit here. Returns how many shadow rays are active.
int RayTracer::Impl::aim_shadow_rays(std::size_t light_index, const SampleRequest* req, int n,
                                     const PacketSurface& surface, ShadingLanes& lanes,
                                     RTCRay16& shadow_rays, int* shadow_valid,
                                     std::array<LightSample, kPacket>& light_samples) const {
    const WorldLight& light = world->lights[light_index];
    RTCRay16& sr = shadow_rays;
    int active = 0;
    for (int i = 0; i < kPacket; ++i) {
        shadow_valid[i] = 0;
        // Inactive lanes still hold well-formed rays.
        sr.org_x[i] = sr.org_y[i] = sr.org_z[i] = 0.0f;
        sr.dir_x[i] = sr.dir_y[i] = 0.0f;
        sr.dir_z[i] = 1.0f;
        sr.tnear[i] = 0.0f;
        sr.tfar[i] = -1.0f;
        sr.time[i] = 0.0f;
        sr.mask[i] = 0;
        sr.id[i] = 0;
        sr.flags[i] = 0;
        if (i >= n || surface.hit[i] == 0.0f) continue;
        ShadingLane& lane = lanes[i];
        LightSample& sample = light_samples[i];
        if (!material_lights[static_cast<std::size_t>(lane.material)][light_index]) continue;
        if (!sample_light(light, lane.position, lane.shading_normal, sample)) continue;
        lane.shadow_total += sample.cosine;
        if (!shadows || !light.shadow) {
            add_light(world->materials[static_cast<std::size_t>(lane.material)], sample, 1.0f,
                      lane.shading_normal, lane.to_eye, lane.diffuse, lane.specular);
            lane.shadow_lit += sample.cosine;
            continue;
        }
        const glm::vec3 origin = lane.position + lane.geometric_normal * lane.offset;
        sr.org_x[i] = origin.x;
        sr.org_y[i] = origin.y;
        sr.org_z[i] = origin.z;
        sr.dir_x[i] = sample.to_light.x;
        sr.dir_y[i] = sample.to_light.y;
        sr.dir_z[i] = sample.to_light.z;
        sr.tfar[i] = std::isinf(sample.distance) ? std::numeric_limits<float>::infinity()
                                                 : sample.distance * (1.0f - 1e-5f) - lane.offset;
        sr.time[i] = req[i].time;
        sr.mask[i] = kMaskShadow;
        sr.id[i] = static_cast<unsigned>(i);
        shadow_valid[i] = -1;
        ++active;
    }
    return active;
}

// A miss holds zero in every user buffer.
void RayTracer::Impl::clear_user_buffers(std::uint32_t slot, fb::SampleBlock& block) const {
    for (int b : active_user_) {
        if (block.user_integer(b))
            block.user_u(b, slot) = 0;
        else
            std::fill_n(block.user(b, slot), block.user_components(b), 0.0f);
    }
}

// A hit's lit colour and user buffers.
void RayTracer::Impl::write_shading(int i, const SampleRequest& request, const RTCRayHit16& rh,
                                    const ShadingLane& lane, const CameraModel& camera,
                                    fb::SampleBlock& block) const {
    const std::uint32_t slot = request.slot;
    const WorldMaterial& mat = world->materials[static_cast<std::size_t>(lane.material)];
    if (ch.color) {
        const glm::vec3 c = mat.ambient + lane.diffuse + lane.specular;
        float* rgba = block.rgba(slot);
        rgba[0] = c.r;
        rgba[1] = c.g;
        rgba[2] = c.b;
    }
    for (int b : active_user_) {
        const UserValue value = user_value(b, i, request, rh, mat, lane, camera);
        if (block.user_integer(b)) {
            block.user_u(b, slot) = value.integer;
        } else {
            float* out = block.user(b, slot);
            const int comps = block.user_components(b);
            for (int c = 0; c < comps; ++c)
                out[c] = value.components[c];
        }
    }
}

// What user buffer `buffer` holds for lane `i`'s hit, by its content.
UserValue RayTracer::Impl::user_value(int buffer, int i, const SampleRequest& request,
                                      const RTCRayHit16& rh, const WorldMaterial& mat,
                                      const ShadingLane& lane, const CameraModel& camera) const {
    UserValue value;
    float* v = value.components;
    const unsigned inst_id = rh.hit.instID[0][i];
    switch (content[buffer]) {
        case fb::UserContent::kMaterial:
            std::copy(mat.fb[buffer].begin(), mat.fb[buffer].end(), v);
            value.integer = static_cast<std::uint32_t>(mat.fb[buffer][0]);
            break;
        case fb::UserContent::kAlbedo:
            v[0] = mat.diffuse.r, v[1] = mat.diffuse.g, v[2] = mat.diffuse.b;
            break;
        case fb::UserContent::kDiffuse:
            v[0] = lane.diffuse.r, v[1] = lane.diffuse.g, v[2] = lane.diffuse.b;
            break;
        case fb::UserContent::kSpecular:
            v[0] = lane.specular.r, v[1] = lane.specular.g, v[2] = lane.specular.b;
            break;
        case fb::UserContent::kShadow: {
            const float s = lane.shadow_total > 0.0f ? lane.shadow_lit / lane.shadow_total : 1.0f;
            v[0] = v[1] = v[2] = s;
            break;
        }
        case fb::UserContent::kP:
            v[0] = lane.position.x, v[1] = lane.position.y, v[2] = lane.position.z;
            break;
        case fb::UserContent::kUv: {
            const Mesh& mesh = *instances[inst_id].mesh;
            if (!mesh.uvs.empty()) {
                const glm::uvec3 tri = mesh.triangles[rh.hit.primID[i]];
                const float bu = rh.hit.u[i], bv = rh.hit.v[i];
                const glm::vec2 uv = (1.0f - bu - bv) * mesh.uvs[tri.x] + bu * mesh.uvs[tri.y] +
                                     bv * mesh.uvs[tri.z];
                v[0] = uv.x;
                v[1] = uv.y;
            } else {
                v[0] = v[1] = 0.0f;
            }
            v[2] = 0.0f;
            break;
        }
        case fb::UserContent::kNg:
            v[0] = lane.geometric_normal.x, v[1] = lane.geometric_normal.y,
            v[2] = lane.geometric_normal.z;
            break;
        case fb::UserContent::kInstance:
            value.integer = instances[inst_id].id;
            v[0] = static_cast<float>(value.integer);
            break;
        case fb::UserContent::kPrimitive:
            value.integer = rh.hit.primID[i] + 1;
            v[0] = static_cast<float>(value.integer);
            break;
        case fb::UserContent::kTime:
            v[0] = request.time;
            break;
        case fb::UserContent::kSamples:
            v[0] = 0.0f;
            break;  // filled by the resolve
        case fb::UserContent::kRasterMotion:
        case fb::UserContent::kBlenderVector: {
            const glm::vec2 f = raster_motion(&instances[inst_id], rh, i, camera);
            const bool nuke = content[buffer] == fb::UserContent::kRasterMotion;
            v[0] = nuke ? f.x : -f.x, v[1] = nuke ? f.y : -f.y;  // forward; Blender: previous
            v[2] = -f.x, v[3] = -f.y;                            // backward; Blender: -next
            break;
        }
    }
    return value;
}

namespace {

// Whether the plan asks for lit colour or a lighting-dependent user buffer.
bool plan_lights(const fb::Plan& plan) {
    const fb::SampleChannels ch = plan.channels();
    bool lighting = ch.color;
    for (int b = 0; b < fb::kUserBufferCount; ++b) {
        using C = fb::UserContent;
        const C c = plan.user[b].content;
        if (ch.user[b] && (c == C::kDiffuse || c == C::kSpecular || c == C::kShadow))
            lighting = true;
    }
    return lighting;
}

}  // namespace

MeshNeeds RayTracer::mesh_needs(const World& world, const fb::Plan& plan) {
    MeshNeeds needs;
    const fb::SampleChannels ch = plan.channels();
    needs.normals = ch.n || plan_lights(plan);  // as need_shading_normal in create()
    for (int b = 0; b < fb::kUserBufferCount; ++b)
        needs.uvs = needs.uvs || (ch.user[b] && plan.user[b].content == fb::UserContent::kUv);
    needs.motion = world.motion;  // vertex motion moves the BVH's second time step
    return needs;
}

RayTracer::RayTracer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RayTracer::~RayTracer() = default;

std::unique_ptr<RayTracer> RayTracer::create(const World& world, const fb::Plan& plan,
                                             Diagnostics& diags) {
    auto impl = std::make_unique<Impl>();
    impl->world = &world;
    impl->ch = plan.channels();
    impl->user = plan.user;
    impl->shadows = world.options->shadow;
    impl->face = world.options->face;
    impl->lighting = impl->ch.color;
    impl->need_material = impl->ch.color;
    for (int b = 0; b < fb::kUserBufferCount; ++b) {
        impl->content[b] = plan.user[b].content;
        if (!impl->ch.user[b]) continue;
        using C = fb::UserContent;
        const C c = plan.user[b].content;
        if (c == C::kDiffuse || c == C::kSpecular || c == C::kShadow) impl->lighting = true;
        if (c == C::kP || c == C::kNg) impl->need_surface = true;
        if (c == C::kMaterial || c == C::kAlbedo) impl->need_material = true;
    }
    if (impl->lighting) impl->need_surface = impl->need_material = true;
    for (int b = 0; b < fb::kUserBufferCount; ++b)
        if (impl->ch.user[b]) impl->active_user_.push_back(b);
    impl->need_shading_normal = mesh_needs(world, plan).normals;
    impl->need_positions = !fb::PixelFilter(plan.filter).is_pixel_box();
    if (!impl->build(diags)) return nullptr;
    return std::unique_ptr<RayTracer>(new RayTracer(std::move(impl)));
}

void RayTracer::trace(const SampleRequest* requests, std::size_t n, const CameraModel& camera,
                      fb::SampleBlock& block, TraceCounters& counters) const {
    for (std::size_t i = 0; i < n; i += kPacket)
        impl_->trace_packet(requests + i, static_cast<int>(std::min<std::size_t>(kPacket, n - i)),
                            camera, block, counters);
}

double RayTracer::raw_primary_rays_per_second(const CameraModel& camera, int spp) const {
    const int w = camera.width(), h = camera.height();
    const int side = std::max(1, static_cast<int>(std::lround(std::sqrt(spp))));
    const auto start = std::chrono::steady_clock::now();
    std::atomic<std::uint64_t> rays{0};
    tbb::parallel_for(
        tbb::blocked_range<int>(0, (h + 3) / 4), [&](const tbb::blocked_range<int>& r) {
            alignas(64) RTCRayHit16 rh;
            alignas(64) int valid[kPacket];
            RTCIntersectContext ctx;
            std::uint64_t local = 0;
            for (int by = r.begin(); by < r.end(); ++by) {
                for (int bx = 0; bx < (w + 3) / 4; ++bx) {
                    for (int s = 0; s < side * side; ++s) {
                        const float ox = (static_cast<float>(s % side) + 0.5f) / side;
                        const float oy = (static_cast<float>(s / side) + 0.5f) / side;
                        for (int i = 0; i < kPacket; ++i) {
                            const int x = bx * 4 + i % 4, y = by * 4 + i / 4;
                            valid[i] = x < w && y < h ? -1 : 0;
                            glm::vec3 o, d;
                            camera.ray(static_cast<float>(x) + ox, static_cast<float>(y) + oy, 0.0f,
                                       o, d);
                            rh.ray.org_x[i] = o.x, rh.ray.org_y[i] = o.y, rh.ray.org_z[i] = o.z;
                            rh.ray.dir_x[i] = d.x, rh.ray.dir_y[i] = d.y, rh.ray.dir_z[i] = d.z;
                            rh.ray.tnear[i] = camera.clip_near();
                            rh.ray.tfar[i] = camera.clip_far();
                            rh.ray.time[i] = 0.0f;
                            rh.ray.mask[i] = kMaskCamera;
                            rh.ray.flags[i] = 0;
                            rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
                            rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
                            local += valid[i] != 0;
                        }
                        rtcInitIntersectContext(&ctx);
                        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
                        rtcIntersect16(valid, impl_->top, &ctx, &rh);
                    }
                }
            }
            rays += local;
        });
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return s > 0 ? static_cast<double>(rays.load()) / s : 0.0;
}

}  // namespace fbtrace::render
