// RayTracer: the Embree scene of a World (one BLAS per object, instances for placement,
// motion as two time steps) and the packet kernel that turns camera samples into records.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "framebuffers/base/diagnostics.h"
#include "framebuffers/plan.h"
#include "framebuffers/sample_block.h"
#include "renderer/camera_model.h"
#include "renderer/sampler.h"
#include "renderer/world.h"

namespace fbtrace::render {

/// Rays traced, for the benchmark's rays per second.
struct TraceCounters {
    std::uint64_t primary = 0;
    std::uint64_t shadow = 0;
};

class RayTracer {
  public:
    /// Builds the Embree scene for `world`, computing per sample what `plan` needs.
    /// Returns nullptr with an error in `diags` if Embree fails.
    static std::unique_ptr<RayTracer> create(const World& world, const fb::Plan& plan,
                                             Diagnostics& diags);
    /// The per-vertex mesh arrays a tracer for `world` and `plan` reads (the rest may be
    /// dropped before create: drop_unused_vertex_data).
    static MeshNeeds mesh_needs(const World& world, const fb::Plan& plan);
    ~RayTracer();
    RayTracer(const RayTracer&) = delete;
    RayTracer& operator=(const RayTracer&) = delete;

    /// Traces `requests[0, n)` in packets, shades the hits and fills every configured column
    /// of their slots in `block`. Thread-safe; `counters` is the caller's.
    void trace(const SampleRequest* requests, std::size_t n, const CameraModel& camera,
               fb::SampleBlock& block, TraceCounters& counters) const;

    /// Baseline for benchmarks: primary rays per second of plain Embree 16-wide packets over
    /// the camera's image (`spp` regular samples per pixel, no shading, every core).
    double raw_primary_rays_per_second(const CameraModel& camera, int spp) const;

    struct Impl;

  private:
    explicit RayTracer(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace fbtrace::render
