// FrameRenderer: the tile loop — sampler, tracer, sample block, resolve — on TBB workers.
#include "renderer/frame_renderer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>

namespace fbtrace::render {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The sampler's batches go to the Embree tracer, counted for the frame's statistics.
class CountingTracer final : public BatchTracer {
  public:
    CountingTracer(const RayTracer& tracer, const CameraModel& camera, TraceCounters& counters,
                   std::uint64_t& samples)
        : tracer_(tracer), camera_(camera), counters_(counters), samples_(samples) {}
    void trace(const SampleRequest* requests, std::size_t count, fb::SampleBlock& block) override {
        tracer_.trace(requests, count, camera_, block, counters_);
        samples_ += count;
    }

  private:
    const RayTracer& tracer_;
    const CameraModel& camera_;
    TraceCounters& counters_;
    std::uint64_t& samples_;
};

}  // namespace

void FrameStats::merge(const FrameStats& o) {
    samples += o.samples;
    final_samples += o.final_samples;
    rays.primary += o.rays.primary;
    rays.shadow += o.rays.shadow;
    tile_seconds += o.tile_seconds;
    resolve_seconds += o.resolve_seconds;
    longest_tile_seconds = std::max(longest_tile_seconds, o.longest_tile_seconds);
}

// Per-thread state, reused from tile to tile.
struct FrameRenderer::Tile {
    fb::SampleBlock block;
    fb::PixelGrid grid;
    fb::ResolveScratch scratch;
    SamplerScratch sampling;
    FrameStats stats;  // this thread's share
    bool configured = false;
};

FrameRenderer::FrameRenderer(const RayTracer& tracer, const CameraModel& camera,
                             const fb::Plan& plan, const SamplerSettings& settings)
    : tracer_(tracer),
      camera_(camera),
      plan_(plan),
      resolver_(plan),
      sampler_(settings, resolver_.filter_halo()) {}

void FrameRenderer::render_tile(const fb::PixelRect& tile, Tile& ctx, fb::FrameBufferSet* out,
                                std::vector<std::uint32_t>* counts) const {
    CountingTracer batches(tracer_, camera_, ctx.stats.rays, ctx.stats.samples);
    sampler_.sample_tile(tile, ctx.sampling, ctx.block, batches, ctx.grid);
    for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x) {
            const std::uint32_t count = ctx.grid.count[ctx.grid.index(x, y)];
            ctx.stats.final_samples += count;
            if (counts) (*counts)[static_cast<std::size_t>(y) * camera_.width() + x] = count;
        }
    if (!out) return;
    const auto resolve_start = std::chrono::steady_clock::now();
    resolver_.resolve(ctx.grid, ctx.block, tile, sampler_.pad(), *out, ctx.scratch);
    ctx.stats.resolve_seconds += seconds_since(resolve_start);
}

std::vector<fb::PixelRect> FrameRenderer::tiles(const fb::PixelRect* region) const {
    fb::PixelRect win = settings().window;
    if (region)
        win = {std::max(win.x0, region->x0), std::max(win.y0, region->y0),
               std::min(win.x1, region->x1), std::min(win.y1, region->y1)};
    // Fewer pixels per tile at high sample counts keeps a tile's samples in cache.
    int ts = settings().tile_size;
    if (settings().max_level >= 3) ts = std::max(8, ts / 2);
    std::vector<fb::PixelRect> tiles;
    for (int y = win.y0; y < win.y1; y += ts)
        for (int x = win.x0; x < win.x1; x += ts)
            tiles.push_back({x, y, std::min(x + ts, win.x1), std::min(y + ts, win.y1)});
    return tiles;
}

FrameStats FrameRenderer::render(fb::FrameBufferSet& out,
                                 const std::function<void(int, int)>& progress,
                                 const fb::PixelRect* region) const {
    const std::vector<fb::PixelRect> all = tiles(region);
    return render_tiles(all, out, progress);
}

// The per-thread contexts of one render_tiles() call and its count of finished tiles.
struct FrameRenderer::TileRun {
    const FrameRenderer& renderer;
    fb::SampleChannels channels;
    std::span<const fb::PixelRect> tiles;
    fb::FrameBufferSet& out;
    const std::function<void(int, int)>& progress;
    tbb::enumerable_thread_specific<Tile> contexts;
    std::atomic<int> done{0};

    // Renders tile t on this thread; returns its context (the tile's grid and samples).
    Tile& render(std::size_t t) {
        Tile& ctx = contexts.local();
        if (!ctx.configured) {
            ctx.block.configure(channels, renderer.plan_);
            ctx.configured = true;
        }
        const auto tile_start = std::chrono::steady_clock::now();
        renderer.render_tile(tiles[t], ctx, &out, nullptr);
        const double tile_seconds = seconds_since(tile_start);
        ctx.stats.tile_seconds += tile_seconds;
        ctx.stats.longest_tile_seconds = std::max(ctx.stats.longest_tile_seconds, tile_seconds);
        return ctx;
    }
    void finished() {
        const int d = ++done;
        if (progress) progress(d, static_cast<int>(tiles.size()));
    }
};

FrameStats FrameRenderer::render_tiles(std::span<const fb::PixelRect> tiles,
                                       fb::FrameBufferSet& out,
                                       const std::function<void(int, int)>& progress) const {
    const auto start = std::chrono::steady_clock::now();
    fb::SampleChannels channels = plan_.channels();
    channels.kept = recording_ != nullptr;
    TileRun run{*this, channels, tiles, out, progress, {}, {0}};
    if (recording_) {
        render_recorded(run);
    } else {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, tiles.size(), 1),
            [&](const tbb::blocked_range<std::size_t>& r) {
                for (std::size_t t = r.begin(); t != r.end(); ++t) {
                    run.render(t);
                    run.finished();
                }
            },
            tbb::simple_partitioner());
    }
    FrameStats stats;
    for (const Tile& ctx : run.contexts)
        stats.merge(ctx.stats);
    stats.tiles = static_cast<int>(tiles.size());
    stats.seconds = seconds_since(start);
    return stats;
}

// Tiles are handed out in order, rendered and encoded in parallel, and written in order: a
// bounded number are in flight, so the memory held for samples does not grow with the frame.
void FrameRenderer::render_recorded(TileRun& run) const {
    SampleRecording& rec = *recording_;
    const fb::PixelRect& window = rec.info->window;
    std::size_t next = 0;
    const auto live = static_cast<std::size_t>(2 * tbb::this_task_arena::max_concurrency() + 2);
    struct Encoded {
        std::vector<std::uint8_t> bytes;
        std::uint64_t samples = 0;
    };
    tbb::parallel_pipeline(
        live, tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                                  [&](tbb::flow_control& fc) -> std::size_t {
                                                      if (next == run.tiles.size()) fc.stop();
                                                      return next++;
                                                  }) &
                  tbb::make_filter<std::size_t, Encoded>(
                      tbb::filter_mode::parallel,
                      [&](std::size_t t) {
                          Tile& ctx = run.render(t);
                          const fb::PixelRect& tile = run.tiles[t];
                          const fb::PixelRect kept{
                              std::max(tile.x0, window.x0), std::max(tile.y0, window.y0),
                              std::min(tile.x1, window.x1), std::min(tile.y1, window.y1)};
                          Encoded e;
                          if (kept.empty()) return e;
                          e.samples = fb::encode_tile(ctx.grid, ctx.block, kept, e.bytes);
                          return e;
                      }) &
                  tbb::make_filter<Encoded, void>(tbb::filter_mode::serial_in_order,
                                                  [&](const Encoded& e) {
                                                      if (!e.bytes.empty() && !rec.failed) {
                                                          rec.failed = !rec.sink->write(e.bytes);
                                                          ++rec.tiles;
                                                          rec.samples += e.samples;
                                                      }
                                                      run.finished();
                                                  }));
}

std::vector<std::uint32_t> FrameRenderer::sample_counts() const {
    std::vector<std::uint32_t> counts(static_cast<std::size_t>(camera_.width()) * camera_.height(),
                                      0);
    const fb::PixelRect& win = settings().window;
    const int ts = settings().tile_size;
    Tile ctx;
    ctx.block.configure(plan_.channels(), plan_);
    for (int y = win.y0; y < win.y1; y += ts)
        for (int x = win.x0; x < win.x1; x += ts)
            render_tile({x, y, std::min(x + ts, win.x1), std::min(y + ts, win.y1)}, ctx, nullptr,
                        &counts);
    return counts;
}

}  // namespace fbtrace::render
