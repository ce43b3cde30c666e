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

    ~Impl() {
        if (top) rtcReleaseScene(top);
        for (RTCScene s : object_scenes)
            if (s) rtcReleaseScene(s);
        if (device) rtcReleaseDevice(device);
    }

    bool build(Diagnostics& diags);
    void trace_packet(const SampleRequest* req, int n, const CameraModel& camera,
                      fb::SampleBlock& block, TraceCounters& counters) const;
    // Materials, lights, colour and user buffers of a traced packet.
    void shade_packet(const SampleRequest* req, int n, const RTCRayHit16& rh, const float* hit,
                      const float* gx, const float* gy, const float* gz, const float* sx,
                      const float* sy, const float* sz, fb::SampleBlock& block,
                      TraceCounters& counters) const;
    std::vector<int> active_user_;  // planned user buffers
};

bool RayTracer::Impl::build(Diagnostics& diags) {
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

    const SceneDesc& scene = *world->scene;
    const bool motion = world->motion;
    object_scenes.assign(scene.objects.size(), nullptr);
    std::vector<bool> used(scene.objects.size(), false);
    for (const WorldInstance& wi : world->instances)
        used[static_cast<std::size_t>(wi.object)] = true;

    for (std::size_t o = 0; o < scene.objects.size(); ++o) {
        const Mesh& mesh = scene.objects[o].mesh;
        if (!used[o] || mesh.triangles.empty()) continue;
        RTCScene s = rtcNewScene(device);
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        const bool two_steps = motion && !mesh.motion.empty();
        rtcSetGeometryTimeStepCount(g, two_steps ? 2 : 1);
        for (unsigned step = 0; step < (two_steps ? 2u : 1u); ++step) {
            auto* v = static_cast<float*>(
                rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, step, RTC_FORMAT_FLOAT3,
                                        3 * sizeof(float), mesh.positions.size()));
            if (!v) break;
            for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
                glm::vec3 p = mesh.positions[i];
                if (step == 1) p += mesh.motion[i];
                v[3 * i] = p.x;
                v[3 * i + 1] = p.y;
                v[3 * i + 2] = p.z;
            }
        }
        auto* idx = static_cast<unsigned*>(
            rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(unsigned), mesh.triangles.size()));
        if (idx) {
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
        object_scenes[o] = s;
    }

    top = rtcNewScene(device);
    instances.resize(world->instances.size());
    for (std::size_t i = 0; i < world->instances.size(); ++i) {
        const WorldInstance& wi = world->instances[i];
        InstanceData& d = instances[i];
        const Mesh& mesh = scene.objects[static_cast<std::size_t>(wi.object)].mesh;
        d.mesh = &mesh;
        d.moving = motion && wi.moving;
        d.vertex_motion = motion && !mesh.motion.empty();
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

    // Which lights each material listens to.
    material_lights.resize(world->materials.size());
    for (std::size_t m = 0; m < world->materials.size(); ++m) {
        const WorldMaterial& wm = world->materials[m];
        material_lights[m].assign(world->lights.size(), wm.all_lights ? 1 : 0);
        for (int l : wm.lights)
            material_lights[m][static_cast<std::size_t>(l)] = 1;
    }

    if (!errors.empty()) {
        diags.error({}, errors);
        return false;
    }
    return true;
}

void RayTracer::Impl::trace_packet(const SampleRequest* req, int n, const CameraModel& camera,
                                   fb::SampleBlock& block, TraceCounters& counters) const {
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[kPacket];
    const float tnear = camera.clip_near();
    const float tfar = camera.clip_far();
    for (int i = 0; i < kPacket; ++i) {
        // Lanes past n repeat the last request, inactive, so every lane holds a sane ray.
        const SampleRequest& r = req[i < n ? i : n - 1];
        valid[i] = i < n ? -1 : 0;
        glm::vec3 o, d;
        camera.ray(r.x, r.y, r.time, o, d);
        rh.ray.org_x[i] = o.x;
        rh.ray.org_y[i] = o.y;
        rh.ray.org_z[i] = o.z;
        rh.ray.dir_x[i] = d.x;
        rh.ray.dir_y[i] = d.y;
        rh.ray.dir_z[i] = d.z;
        rh.ray.tnear[i] = tnear;
        rh.ray.tfar[i] = tfar;
        rh.ray.time[i] = r.time;
        rh.ray.mask[i] = kMaskCamera;
        rh.ray.id[i] = static_cast<unsigned>(i);
        rh.ray.flags[i] = 0;
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, top, &ctx, &rh);
    counters.primary += static_cast<std::uint64_t>(n);

    // Stage 1, per lane: world-space geometric and (interpolated) shading normals, unnormalised.
    alignas(64) float hit[kPacket];
    alignas(64) float gx[kPacket], gy[kPacket], gz[kPacket];
    alignas(64) float sx[kPacket], sy[kPacket], sz[kPacket];
    const InstanceData* inst_of[kPacket];
    for (int i = 0; i < kPacket; ++i) {
        const unsigned id = rh.hit.instID[0][i];
        const bool h = i < n && id != RTC_INVALID_GEOMETRY_ID;
        hit[i] = h ? 1.0f : 0.0f;
        inst_of[i] = h ? &instances[id] : nullptr;
        if (!h) {
            gx[i] = gy[i] = gz[i] = sx[i] = sy[i] = sz[i] = 0.0f;
            continue;
        }
        const InstanceData& inst = instances[id];
        glm::mat3 moving;
        if (inst.moving) {
            const float t = rh.ray.time[i];
            moving = inst.normal_from_object[0] * (1.0f - t) + inst.normal_from_object[1] * t;
        }
        const glm::mat3& nm = inst.moving ? moving : inst.normal_from_object[0];
        const glm::vec3 g = nm * glm::vec3(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]);
        gx[i] = g.x, gy[i] = g.y, gz[i] = g.z;
        glm::vec3 sn = g;
        if (need_shading_normal && !inst.mesh->normals.empty()) {
            const glm::uvec3 tri = inst.mesh->triangles[rh.hit.primID[i]];
            const glm::vec3 v = nm * bary(inst.mesh->normals, tri, rh.hit.u[i], rh.hit.v[i]);
            // A null or non-finite interpolated normal falls back to the geometric one.
            const float v2 = glm::dot(v, v);
            if (v2 > 0.0f && v2 < INFINITY) sn = v;
        }
        sx[i] = sn.x, sy[i] = sn.y, sz[i] = sn.z;
    }
    // Stage 2, arithmetic only so the compiler can vectorise it: normalise both normals, turn
    // the geometric one to face the ray and the shading one to its side. Misses stay null.
    for (int i = 0; i < kPacket; ++i) {
        const float d = gx[i] * rh.ray.dir_x[i] + gy[i] * rh.ray.dir_y[i] + gz[i] * rh.ray.dir_z[i];
        const float g2 = std::max(gx[i] * gx[i] + gy[i] * gy[i] + gz[i] * gz[i], 1e-30f);
        const float ginv = 1.0f / std::sqrt(g2);
        const float gs = std::copysign(ginv, -d);  // d = 0 grazes: either side will do
        gx[i] *= gs, gy[i] *= gs, gz[i] *= gs;
        const float s2 = std::max(sx[i] * sx[i] + sy[i] * sy[i] + sz[i] * sz[i], 1e-30f);
        const float sinv = 1.0f / std::sqrt(s2);
        const float side = sx[i] * gx[i] + sy[i] * gy[i] + sz[i] * gz[i];
        const float ss = std::copysign(sinv, side);
        sx[i] *= ss, sy[i] *= ss, sz[i] *= ss;
    }

    // Stage 3: the columns every plan may ask for.
    for (int i = 0; i < n; ++i) {
        const std::uint32_t slot = req[i].slot;
        if (need_positions) {
            block.x(slot) = req[i].x;
            block.y(slot) = req[i].y;
        }
        float* rgba = block.rgba(slot);
        rgba[0] = rgba[1] = rgba[2] = 0.0f;
        rgba[3] = hit[i];
        if (ch.z) block.z(slot) = hit[i] != 0.0f ? rh.ray.tfar[i] : 0.0f;
        if (ch.n) {
            float* out = block.n(slot);
            out[0] = sx[i], out[1] = sy[i], out[2] = sz[i];
        }
        if (ch.tag) block.tag(slot) = inst_of[i] ? inst_of[i]->label : 0u;
        if (ch.m) {
            glm::vec3 mv(0.0f);
            const InstanceData* inst = inst_of[i];
            if (inst && (inst->moving || inst->vertex_motion || camera.moving())) {
                const Mesh& mesh = *inst->mesh;
                const glm::uvec3 tri = mesh.triangles[rh.hit.primID[i]];
                const float u = rh.hit.u[i], v = rh.hit.v[i];
                const glm::vec3 p0 = bary(mesh.positions, tri, u, v);
                const glm::vec3 p1 = inst->vertex_motion ? p0 + bary(mesh.motion, tri, u, v) : p0;
                // With a moving camera, m is the motion relative to the camera, in the world
                // space of the camera at time 0 (docs/semantics.md).
                glm::vec3 end = glm::vec3(inst->world_from_object[1] * glm::vec4(p1, 1.0f));
                if (camera.moving()) end = camera.relative_to_start(end);
                mv = end - glm::vec3(inst->world_from_object[0] * glm::vec4(p0, 1.0f));
            }
            float* out = block.m(slot);
            out[0] = mv.x, out[1] = mv.y, out[2] = mv.z;
        }
    }
    if (!need_material && !need_surface && active_user_.empty()) return;
    shade_packet(req, n, rh, hit, gx, gy, gz, sx, sy, sz, block, counters);
}

void RayTracer::Impl::shade_packet(const SampleRequest* req, int n, const RTCRayHit16& rh,
                                   const float* hit, const float* gx, const float* gy,
                                   const float* gz, const float* sx, const float* sy,
                                   const float* sz, fb::SampleBlock& block,
                                   TraceCounters& counters) const {
    // Per-lane surface data needed across the shadow packets.
    struct Lane {
        int material;
        glm::vec3 p, ng, ns, view;
        float eps;
        glm::vec3 diffuse, specular;
        float shadow_lit, shadow_total;
    };
    std::array<Lane, kPacket> lanes;
    const World& w = *world;
    for (int i = 0; i < n; ++i) {
        Lane& L = lanes[i];
        L.material = 0;
        if (hit[i] == 0.0f) continue;
        const unsigned id = rh.hit.instID[0][i];
        L.ng = glm::vec3(gx[i], gy[i], gz[i]);
        L.ns = glm::vec3(sx[i], sy[i], sz[i]);
        if (need_material) L.material = w.material_of(w.instances[id], rh.hit.primID[i]);
        if (need_surface) {
            const glm::vec3 org(rh.ray.org_x[i], rh.ray.org_y[i], rh.ray.org_z[i]);
            const glm::vec3 dir(rh.ray.dir_x[i], rh.ray.dir_y[i], rh.ray.dir_z[i]);
            const float t = rh.ray.tfar[i];
            L.p = org + t * dir;
            L.view = -dir * (1.0f / std::sqrt(glm::dot(dir, dir)));
            L.eps = 4e-6f * std::max(max_abs(L.p), t * max_abs(dir)) + 1e-30f;
        }
        L.diffuse = glm::vec3(0.0f);
        L.specular = glm::vec3(0.0f);
        L.shadow_lit = 0.0f;
        L.shadow_total = 0.0f;
    }

    // Direct lighting: one shadow packet per light.
    if (lighting) {
        for (std::size_t li = 0; li < w.lights.size(); ++li) {
            const WorldLight& light = w.lights[li];
            alignas(64) RTCRay16 sr;
            alignas(64) int svalid[kPacket];
            std::array<LightSample, kPacket> ls;
            int active = 0;
            for (int i = 0; i < kPacket; ++i) {
                svalid[i] = 0;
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
                if (i >= n || hit[i] == 0.0f) continue;
                Lane& L = lanes[i];
                if (!material_lights[static_cast<std::size_t>(L.material)][li]) continue;
                if (!sample_light(light, L.p, L.ns, ls[i])) continue;
                L.shadow_total += ls[i].cosine;
                if (!shadows || !light.shadow) {
                    add_light(w.materials[static_cast<std::size_t>(L.material)], ls[i], 1.0f, L.ns,
                              L.view, L.diffuse, L.specular);
                    L.shadow_lit += ls[i].cosine;
                    continue;
                }
                const glm::vec3 o = L.p + L.ng * L.eps;
                sr.org_x[i] = o.x;
                sr.org_y[i] = o.y;
                sr.org_z[i] = o.z;
                sr.dir_x[i] = ls[i].to_light.x;
                sr.dir_y[i] = ls[i].to_light.y;
                sr.dir_z[i] = ls[i].to_light.z;
                sr.tfar[i] = std::isinf(ls[i].distance) ? std::numeric_limits<float>::infinity()
                                                        : ls[i].distance * (1.0f - 1e-5f) - L.eps;
                sr.time[i] = req[i].time;
                sr.mask[i] = kMaskShadow;
                sr.id[i] = static_cast<unsigned>(i);
                svalid[i] = -1;
                ++active;
            }
            if (active == 0) continue;
            // Embree 3.13's coherent occlusion kernel was seen to loop forever on such
            // packets; the incoherent one is used for shadow rays.
            RTCIntersectContext sctx;
            rtcInitIntersectContext(&sctx);
            sctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
            rtcOccluded16(svalid, top, &sctx, &sr);
            counters.shadow += static_cast<std::uint64_t>(active);
            for (int i = 0; i < kPacket; ++i) {
                if (!svalid[i]) continue;
                Lane& L = lanes[i];
                const bool occluded = sr.tfar[i] == -std::numeric_limits<float>::infinity();
                const float vis = occluded ? light.factor : 1.0f;
                add_light(w.materials[static_cast<std::size_t>(L.material)], ls[i], vis, L.ns,
                          L.view, L.diffuse, L.specular);
                L.shadow_lit += vis * ls[i].cosine;
            }
        }
    }

    // Colour and user buffers.
    for (int i = 0; i < n; ++i) {
        if (hit[i] == 0.0f) {
            const std::uint32_t slot = req[i].slot;
            for (int b : active_user_) {
                if (block.user_integer(b))
                    block.user_u(b, slot) = 0;
                else
                    std::fill_n(block.user(b, slot), block.user_components(b), 0.0f);
            }
            continue;
        }
        const Lane& L = lanes[i];
        const std::uint32_t slot = req[i].slot;
        const WorldMaterial& mat = w.materials[static_cast<std::size_t>(L.material)];
        if (ch.color) {
            const glm::vec3 c = mat.ambient + L.diffuse + L.specular;
            float* rgba = block.rgba(slot);
            rgba[0] = c.r;
            rgba[1] = c.g;
            rgba[2] = c.b;
        }
        const unsigned inst_id = rh.hit.instID[0][i];
        for (int b : active_user_) {
            float v[4] = {0.0f, 0.0f, 0.0f, 1.0f};
            std::uint32_t iv = 0;
            switch (content[b]) {
                case fb::UserContent::kMaterial:
                    std::copy(mat.fb[b].begin(), mat.fb[b].end(), v);
                    iv = static_cast<std::uint32_t>(mat.fb[b][0]);
                    break;
                case fb::UserContent::kAlbedo:
                    v[0] = mat.diffuse.r, v[1] = mat.diffuse.g, v[2] = mat.diffuse.b;
                    break;
                case fb::UserContent::kDiffuse:
                    v[0] = L.diffuse.r, v[1] = L.diffuse.g, v[2] = L.diffuse.b;
                    break;
                case fb::UserContent::kSpecular:
                    v[0] = L.specular.r, v[1] = L.specular.g, v[2] = L.specular.b;
                    break;
                case fb::UserContent::kShadow: {
                    const float s = L.shadow_total > 0.0f ? L.shadow_lit / L.shadow_total : 1.0f;
                    v[0] = v[1] = v[2] = s;
                    break;
                }
                case fb::UserContent::kP:
                    v[0] = L.p.x, v[1] = L.p.y, v[2] = L.p.z;
                    break;
                case fb::UserContent::kUv: {
                    const Mesh& mesh = *instances[inst_id].mesh;
                    if (!mesh.uvs.empty()) {
                        const glm::uvec3 tri = mesh.triangles[rh.hit.primID[i]];
                        const float bu = rh.hit.u[i], bv = rh.hit.v[i];
                        const glm::vec2 uv = (1.0f - bu - bv) * mesh.uvs[tri.x] +
                                             bu * mesh.uvs[tri.y] + bv * mesh.uvs[tri.z];
                        v[0] = uv.x;
                        v[1] = uv.y;
                    } else {
                        v[0] = v[1] = 0.0f;
                    }
                    v[2] = 0.0f;
                    break;
                }
                case fb::UserContent::kNg:
                    v[0] = L.ng.x, v[1] = L.ng.y, v[2] = L.ng.z;
                    break;
                case fb::UserContent::kInstance:
                    iv = instances[inst_id].id;
                    v[0] = static_cast<float>(iv);
                    break;
                case fb::UserContent::kPrimitive:
                    iv = rh.hit.primID[i] + 1;
                    v[0] = static_cast<float>(iv);
                    break;
                case fb::UserContent::kTime:
                    v[0] = req[i].time;
                    break;
                case fb::UserContent::kSamples:
                    v[0] = 0.0f;
                    break;  // filled by the resolve
            }
            if (block.user_integer(b)) {
                block.user_u(b, slot) = iv;
            } else {
                float* out = block.user(b, slot);
                const int comps = block.user_components(b);
                for (int c = 0; c < comps; ++c)
                    out[c] = v[c];
            }
        }
    }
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
    impl->need_shading_normal = impl->ch.n || impl->lighting;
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
