// FrameRenderer: the tile loop. Each tile samples its pixels and borders (coarse lattice,
// contrast-driven refinement), traces them in packets and resolves its pixels, so a tile's
// bytes depend only on deterministic samples — never on threads or tile order.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>

#include "framebuffers/frame_buffer_set.h"
#include "framebuffers/plan.h"
#include "framebuffers/resolve.h"
#include "renderer/camera_model.h"
#include "renderer/ray_tracer.h"
#include "renderer/sample_pattern.h"

namespace fbtrace::render {

/// The sampler of SPEC.md §4 for one frame.
struct SamplerSettings {
    int min_level = -2;
    int max_level = 0;
    std::array<float, 4> contrast = {0.1f, 0.1f, 0.1f, 0.1f};
    bool refine_on_labels = false;  // labels planned: refine where they differ
    PatternParams pattern;
    fb::PixelRect window;  // the sampled part of the image
    int tile_size = 32;
};

/// What a frame cost.
struct FrameStats {
    std::uint64_t samples = 0;        // samples traced, including decision-only ones
    std::uint64_t final_samples = 0;  // samples that the tiles' pixels hold
    TraceCounters rays;
    double seconds = 0;
    double tile_seconds = 0;     // thread-seconds spent in tiles (sampling, tracing, resolve)
    double resolve_seconds = 0;  // of which the frame-buffer resolve (thread-seconds)
};

class FrameRenderer {
  public:
    FrameRenderer(const RayTracer& tracer, const CameraModel& camera, const fb::Plan& plan,
                  const SamplerSettings& settings);

    /// Renders every tile into `out` (sized to the camera's resolution) on the current TBB
    /// arena. `progress(done, total)` is called from worker threads after each tile.
    /// `region`, if given, limits the render to those pixels (the rest of `out` is left as
    /// it is): regions rendered apart give exactly the pixels a whole render gives.
    FrameStats render(fb::FrameBufferSet& out, const std::function<void(int, int)>& progress = {},
                      const fb::PixelRect* region = nullptr) const;

    /// Per-pixel count of final samples (tests): the same sampling, without shading output.
    std::vector<std::uint32_t> sample_counts() const;

    const SamplerSettings& settings() const { return settings_; }

  private:
    struct Tile;
    void render_tile(const fb::PixelRect& tile, Tile& ctx, fb::FrameBufferSet* out,
                     std::vector<std::uint32_t>* counts) const;

    const RayTracer& tracer_;
    const CameraModel& camera_;
    const fb::Plan& plan_;
    SamplerSettings settings_;
    fb::Resolver resolver_;
    int pad_ = 0;  // how far an unsampled pixel may be from its sampled neighbours
    // Lattice coordinates of coarse level min + i (SPEC.md: spacing 2^|level|, the last row
    // and column always sampled).
    std::vector<std::vector<int>> xs_, ys_;
};

}  // namespace fbtrace::render
