// RayTracer: the Embree scene of a World and the packet kernel (the only Embree include).
#include "renderer/ray_tracer.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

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

glm::vec3 bary(const std::vector<glm::vec3>& v, const glm::uvec3& tri, float u, float w) {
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
    bool lighting = false;      // lit colour or a lighting-dependent user buffer
    bool shadows = true;
    std::array<fb::UserContent, fb::kUserBufferCount> content{};
    std::vector<InstanceData> instances;
    std::vector<std::vector<std::uint8_t>> material_lights;  // [material][light]
    Face face = Face::kBoth;
    std::string errors;
    RTCDevice device = nullptr;
    RTCScene top = nullptr;
    std::vector<RTCScene> object_scenes;
    std::size_t triangles = 0;

    ~Impl() {
        if (top) rtcReleaseScene(top);
        for (RTCScene s : object_scenes)
            if (s) rtcReleaseScene(s);
        if (device) rtcReleaseDevice(device);
    }

    bool build(Diagnostics& diags);
    void trace_packet(const SampleRequest* req, int n, const CameraModel& camera,
                      fb::SampleBlock& block, TraceCounters& counters) const;
};

bool RayTracer::Impl::build(Diagnostics& diags) {
    device = rtcNewDevice("verbose=0");
    if (!device) {
        diags.error({}, "cannot create the Embree device (error " +
                            std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
        return false;
    }
    rtcSetDeviceErrorFunction(device, error_callback, &errors);

    const SceneDesc& scene = *world->scene;
    const bool motion = world->motion;
    object_scenes.assign(scene.objects.size(), nullptr);
    std::vector<bool> used(scene.objects.size(), false);
    for (const WorldInstance& wi : world->instances) used[static_cast<std::size_t>(wi.object)] = true;

    for (std::size_t o = 0; o < scene.objects.size(); ++o) {
        const Mesh& mesh = scene.objects[o].mesh;
        if (!used[o] || mesh.triangles.empty()) continue;
        RTCScene s = rtcNewScene(device);
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        const bool two_steps = motion && !mesh.motion.empty();
        rtcSetGeometryTimeStepCount(g, two_steps ? 2 : 1);
        for (unsigned step = 0; step < (two_steps ? 2u : 1u); ++step) {
            auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
                g, RTC_BUFFER_TYPE_VERTEX, step, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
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
        auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
            mesh.triangles.size()));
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
        triangles += mesh.triangles.size();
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
                for (int r = 0; r < 3; ++r) xfm[3 * c + r] = static_cast<float>(m[c][r]);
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
        for (int l : wm.lights) material_lights[m][static_cast<std::size_t>(l)] = 1;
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
        if (i >= n) {
            valid[i] = 0;
            continue;
        }
        valid[i] = -1;
        glm::vec3 o, d;
        camera.ray(req[i].x, req[i].y, o, d);
        rh.ray.org_x[i] = o.x;
        rh.ray.org_y[i] = o.y;
        rh.ray.org_z[i] = o.z;
        rh.ray.dir_x[i] = d.x;
        rh.ray.dir_y[i] = d.y;
        rh.ray.dir_z[i] = d.z;
        rh.ray.tnear[i] = tnear;
        rh.ray.tfar[i] = tfar;
        rh.ray.time[i] = req[i].time;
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

    // Per-lane surface data needed after the shadow rays.
    struct Lane {
        bool hit;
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
        const std::uint32_t slot = req[i].slot;
        block.x(slot) = req[i].x;
        block.y(slot) = req[i].y;
        const unsigned inst_id = rh.hit.instID[0][i];
        L.hit = inst_id != RTC_INVALID_GEOMETRY_ID;
        float* rgba = block.rgba(slot);
        if (!L.hit) {
            rgba[0] = rgba[1] = rgba[2] = rgba[3] = 0.0f;
            if (ch.z) block.z(slot) = 0.0f;
            if (ch.n) std::fill_n(block.n(slot), 3, 0.0f);
            if (ch.m) std::fill_n(block.m(slot), 3, 0.0f);
            if (ch.tag) block.tag(slot) = 0;
            for (int b = 0; b < fb::kUserBufferCount; ++b) {
                if (!ch.user[b]) continue;
                if (block.user_integer(b))
                    block.user_u(b, slot) = 0;
                else
                    std::fill_n(block.user(b, slot), block.user_components(b), 0.0f);
            }
            continue;
        }
        const InstanceData& inst = instances[inst_id];
        const std::uint32_t prim = rh.hit.primID[i];
        const float u = rh.hit.u[i], v = rh.hit.v[i];
        const float t = rh.ray.tfar[i];
        const float time = req[i].time;
        const glm::vec3 org(rh.ray.org_x[i], rh.ray.org_y[i], rh.ray.org_z[i]);
        const glm::vec3 dir(rh.ray.dir_x[i], rh.ray.dir_y[i], rh.ray.dir_z[i]);
        const glm::mat3 nm = inst.moving ? inst.normal_from_object[0] * (1.0f - time) +
                                               inst.normal_from_object[1] * time
                                         : inst.normal_from_object[0];
        glm::vec3 ng = glm::normalize(nm * glm::vec3(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]));
        if (glm::dot(ng, dir) > 0.0f) ng = -ng;  // face the ray
        glm::vec3 ns = ng;
        const Mesh& mesh = *inst.mesh;
        const glm::uvec3 tri = mesh.triangles[prim];
        if (!mesh.normals.empty()) {
            const glm::vec3 s = nm * bary(mesh.normals, tri, u, v);
            const float len = glm::length(s);
            if (len > 0.0f && std::isfinite(len)) {
                ns = s / len;
                if (glm::dot(ns, ng) < 0.0f) ns = -ns;
            }
        }
        L.p = org + t * dir;
        L.ng = ng;
        L.ns = ns;
        L.view = -glm::normalize(dir);
        L.eps = 4e-6f * std::max(max_abs(L.p), t * max_abs(dir)) + 1e-30f;
        L.material = w.material_of(w.instances[inst_id], prim);
        L.diffuse = glm::vec3(0.0f);
        L.specular = glm::vec3(0.0f);
        L.shadow_lit = 0.0f;
        L.shadow_total = 0.0f;

        if (ch.z) block.z(slot) = t;
        if (ch.n) {
            float* out = block.n(slot);
            out[0] = ns.x;
            out[1] = ns.y;
            out[2] = ns.z;
        }
        if (ch.m) {
            glm::vec3 mv(0.0f);
            if (inst.moving || inst.vertex_motion) {
                const glm::vec3 p0 = bary(mesh.positions, tri, u, v);
                const glm::vec3 p1 = inst.vertex_motion ? p0 + bary(mesh.motion, tri, u, v) : p0;
                mv = glm::vec3(inst.world_from_object[1] * glm::vec4(p1, 1.0f)) -
                     glm::vec3(inst.world_from_object[0] * glm::vec4(p0, 1.0f));
            }
            float* out = block.m(slot);
            out[0] = mv.x;
            out[1] = mv.y;
            out[2] = mv.z;
        }
        if (ch.tag) block.tag(slot) = inst.label;
        rgba[3] = 1.0f;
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
                if (i >= n || !lanes[i].hit) continue;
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
                sr.tnear[i] = 0.0f;
                sr.tfar[i] = std::isinf(ls[i].distance)
                                 ? std::numeric_limits<float>::infinity()
                                 : ls[i].distance * (1.0f - 1e-5f) - L.eps;
                sr.time[i] = req[i].time;
                sr.mask[i] = kMaskShadow;
                sr.id[i] = static_cast<unsigned>(i);
                sr.flags[i] = 0;
                svalid[i] = -1;
                ++active;
            }
            if (active == 0) continue;
            RTCIntersectContext sctx;
            rtcInitIntersectContext(&sctx);
            sctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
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
        const Lane& L = lanes[i];
        if (!L.hit) continue;
        const std::uint32_t slot = req[i].slot;
        const WorldMaterial& mat = w.materials[static_cast<std::size_t>(L.material)];
        float* rgba = block.rgba(slot);
        if (ch.color) {
            const glm::vec3 c = mat.ambient + L.diffuse + L.specular;
            rgba[0] = c.r;
            rgba[1] = c.g;
            rgba[2] = c.b;
        } else {
            rgba[0] = rgba[1] = rgba[2] = 0.0f;
        }
        for (int b = 0; b < fb::kUserBufferCount; ++b) {
            if (!ch.user[b]) continue;
            float v[4] = {0.0f, 0.0f, 0.0f, 1.0f};
            std::uint32_t iv = 0;
            const unsigned inst_id = rh.hit.instID[0][i];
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
                case fb::UserContent::kP: v[0] = L.p.x, v[1] = L.p.y, v[2] = L.p.z; break;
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
                case fb::UserContent::kNg: v[0] = L.ng.x, v[1] = L.ng.y, v[2] = L.ng.z; break;
                case fb::UserContent::kInstance:
                    iv = instances[inst_id].id;
                    v[0] = static_cast<float>(iv);
                    break;
                case fb::UserContent::kPrimitive:
                    iv = rh.hit.primID[i] + 1;
                    v[0] = static_cast<float>(iv);
                    break;
                case fb::UserContent::kTime: v[0] = req[i].time; break;
                case fb::UserContent::kSamples: v[0] = 0.0f; break;  // filled by the resolve
            }
            if (block.user_integer(b)) {
                block.user_u(b, slot) = iv;
            } else {
                float* out = block.user(b, slot);
                const int comps = block.user_components(b);
                for (int c = 0; c < comps; ++c) out[c] = v[c];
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
    for (int b = 0; b < fb::kUserBufferCount; ++b) {
        impl->content[b] = plan.user[b].content;
        if (!impl->ch.user[b]) continue;
        const fb::UserContent c = plan.user[b].content;
        if (c == fb::UserContent::kDiffuse || c == fb::UserContent::kSpecular ||
            c == fb::UserContent::kShadow)
            impl->lighting = true;
    }
    if (!impl->build(diags)) return nullptr;
    return std::unique_ptr<RayTracer>(new RayTracer(std::move(impl)));
}

void RayTracer::trace(const SampleRequest* requests, std::size_t n, const CameraModel& camera,
                      fb::SampleBlock& block, TraceCounters& counters) const {
    for (std::size_t i = 0; i < n; i += kPacket)
        impl_->trace_packet(requests + i, static_cast<int>(std::min<std::size_t>(kPacket, n - i)),
                            camera, block, counters);
}

std::size_t RayTracer::triangle_count() const { return impl_->triangles; }

}  // namespace fbtrace::render
