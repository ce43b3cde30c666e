// FrameRenderer: the tile loop. Each tile has the sampler choose its pixels' and borders'
// samples, the tracer fill them in packets and the resolver turn them into pixels, so a
// tile's bytes depend only on deterministic samples — never on threads or tile order.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "framebuffers/frame_buffer_set.h"
#include "framebuffers/plan.h"
#include "framebuffers/resolve.h"
#include "framebuffers/sample_file.h"
#include "renderer/camera_model.h"
#include "renderer/ray_tracer.h"
#include "renderer/sampler.h"

namespace fbtrace::render {

/// What a frame cost.
struct FrameStats {
    std::uint64_t samples = 0;        // samples traced, including decision-only ones
    std::uint64_t final_samples = 0;  // samples that the tiles' pixels hold
    TraceCounters rays;
    double seconds = 0;
    double tile_seconds = 0;          // thread-seconds spent in tiles (sampling, tracing, resolve)
    double resolve_seconds = 0;       // of which the frame-buffer resolve (thread-seconds)
    int tiles = 0;                    // tiles the frame was cut into
    double longest_tile_seconds = 0;  // the slowest tile: no thread count finishes sooner

    /// Adds `other`'s counts and times (tiles and seconds are left to the caller).
    void merge(const FrameStats& other);
};

/// `fbtrace --keep-samples`: where a render writes every tile's samples of the window, in
/// the tiles' order whatever the threads (docs/samples-file.md).
struct SampleRecording {
    fb::SampleSink* sink = nullptr;
    const fb::SampleFrameInfo* info = nullptr;  // the frame's header: plan and window
    bool failed = false;                        // the sink refused bytes: the rest is dropped
    std::uint32_t tiles = 0;                    // tile chunks written
    std::uint64_t samples = 0;                  // samples in them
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

    /// The tiles render() cuts the frame (or `region` of it) into, in its order. The pixels of
    /// a tile depend only on the tile: any subset rendered anywhere gives render()'s pixels.
    std::vector<fb::PixelRect> tiles(const fb::PixelRect* region = nullptr) const;

    /// Renders `tiles` into `out` on the current TBB arena, as render() does all of them;
    /// `progress(done, total)` counts these tiles. The stats cover only these tiles.
    FrameStats render_tiles(std::span<const fb::PixelRect> tiles, fb::FrameBufferSet& out,
                            const std::function<void(int, int)>& progress = {}) const;

    /// Per-pixel count of final samples (tests): the same sampling, without shading output.
    std::vector<std::uint32_t> sample_counts() const;

    const SamplerSettings& settings() const { return sampler_.settings(); }
    /// How far an unsampled pixel takes its values from (the sampler's padding reach).
    int pad() const { return sampler_.pad(); }

    /// Makes render_tiles() write each tile's samples to `recording` (null: none, the
    /// default, at no cost). Tiles then finish in order through a bounded pipeline.
    void record_samples(SampleRecording* recording) { recording_ = recording; }

  private:
    struct Tile;
    void render_tile(const fb::PixelRect& tile, Tile& ctx, fb::FrameBufferSet* out,
                     std::vector<std::uint32_t>* counts) const;
    /// render_tiles() with a recording: the tiles' samples go to it in order.
    struct TileRun;
    void render_recorded(TileRun& run) const;

    const RayTracer& tracer_;
    const CameraModel& camera_;
    const fb::Plan& plan_;
    fb::Resolver resolver_;
    Sampler sampler_;  // after resolver_: it is given the filter's halo
    SampleRecording* recording_ = nullptr;
};

}  // namespace fbtrace::render
