// FrameRenderer: the tile loop, the sampler's levels and refinement, and the resolve.
#include "renderer/frame_renderer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace fbtrace::render {
namespace {

constexpr std::int8_t kUnsampled = -128;
constexpr std::int8_t kCoarse = -1;  // one centre sample, from the coarse lattice; final

std::vector<int> lattice(int lo, int hi, int spacing) {
    std::vector<int> v;
    for (int x = lo; x < hi; x += spacing)
        v.push_back(x);
    if (v.empty() || v.back() != hi - 1) v.push_back(hi - 1);
    return v;
}

// Visits the pixels of `r` in 4×4 blocks so consecutive requests are close together.
template <class Fn>
void for_each_blocked(const fb::PixelRect& r, Fn&& fn) {
    for (int by = r.y0; by < r.y1; by += 4)
        for (int bx = r.x0; bx < r.x1; bx += 4)
            for (int y = by; y < std::min(by + 4, r.y1); ++y)
                for (int x = bx; x < std::min(bx + 4, r.x1); ++x)
                    fn(x, y);
}

}  // namespace

// Per-thread state, reused from tile to tile.
struct FrameRenderer::Tile {
    fb::SampleBlock block;
    fb::PixelGrid grid;
    fb::ResolveScratch scratch;
    std::vector<SampleRequest> requests;
    fb::PixelRect area;              // where pixel state is kept
    std::vector<std::int8_t> level;  // final level per pixel
    std::vector<std::int32_t> sets;  // first slot of the set at level k (k >= 0), or -1
    int levels = 1;                  // set slots per pixel
    TraceCounters counters;
    std::uint64_t samples = 0;
    std::uint64_t final_samples = 0;
    double tile_seconds = 0;
    double resolve_seconds = 0;
    bool configured = false;

    std::size_t at(int x, int y) const {
        return static_cast<std::size_t>(y - area.y0) * static_cast<std::size_t>(area.width()) +
               static_cast<std::size_t>(x - area.x0);
    }
    std::int32_t& set(int x, int y, int k) {
        return sets[at(x, y) * static_cast<std::size_t>(levels) + static_cast<std::size_t>(k)];
    }
};

FrameRenderer::FrameRenderer(const RayTracer& tracer, const CameraModel& camera,
                             const fb::Plan& plan, const SamplerSettings& settings)
    : tracer_(tracer), camera_(camera), plan_(plan), settings_(settings), resolver_(plan) {
    settings_.max_level = std::max(settings_.max_level, settings_.min_level);
    settings_.pattern.jitter = std::clamp(settings_.pattern.jitter, 0.0f, 1.0f);
    const fb::PixelRect& w = settings_.window;
    if (settings_.min_level < 0) {
        const int s = 1 << -settings_.min_level;
        pad_ = static_cast<int>(std::ceil(s * std::sqrt(2.0))) + 1;
        for (int k = settings_.min_level; k < 0; ++k) {
            xs_.push_back(lattice(w.x0, w.x1, 1 << -k));
            ys_.push_back(lattice(w.y0, w.y1, 1 << -k));
        }
    }
}

void FrameRenderer::render_tile(const fb::PixelRect& tile, Tile& ctx, fb::FrameBufferSet* out,
                                std::vector<std::uint32_t>* counts) const {
    const fb::PixelRect& win = settings_.window;
    const int min = settings_.min_level;
    const int max = settings_.max_level;
    const int halo = resolver_.filter_halo();
    const bool fine_adaptive = max > std::max(min, 0);
    const int spacing = min < 0 ? 1 << -min : 1;
    auto clip = [&](const fb::PixelRect& r, int n) {
        return fb::PixelRect{std::max(win.x0, r.x0 - n), std::max(win.y0, r.y0 - n),
                             std::min(win.x1, r.x1 + n), std::min(win.y1, r.y1 + n)};
    };
    const fb::PixelRect zone = clip(tile, pad_ + halo);  // pixels whose samples are needed
    ctx.area = clip(zone, std::max(min < 0 ? spacing : 0, fine_adaptive ? 1 : 0));
    ctx.levels = std::max(max, 0) + 1;
    const std::size_t npix = static_cast<std::size_t>(ctx.area.width()) * ctx.area.height();
    ctx.level.assign(npix, kUnsampled);
    ctx.sets.assign(npix * static_cast<std::size_t>(ctx.levels), -1);
    ctx.block.clear();
    ctx.requests.clear();
    ctx.grid.reset(zone, min < 0);

    auto request_set = [&](int x, int y, int k) {
        std::int32_t& first = ctx.set(x, y, k);
        if (first >= 0) return;
        const int n = 1 << (2 * k);
        first = static_cast<std::int32_t>(ctx.block.append(static_cast<std::size_t>(n)));
        for (int i = 0; i < n; ++i) {
            const SamplePosition p = sample_position(x, y, k, i, settings_.pattern);
            ctx.requests.push_back({p.x, p.y, p.time, static_cast<std::uint32_t>(first + i)});
        }
    };
    auto flush = [&] {
        tracer_.trace(ctx.requests.data(), ctx.requests.size(), camera_, ctx.block, ctx.counters);
        ctx.samples += ctx.requests.size();
        ctx.requests.clear();
    };
    // Contrast test over sample ranges: any of R, G, B, A differs by more than the contrast,
    // or (labels planned) two labels differ.
    struct Range {
        float lo[4], hi[4];
        std::uint32_t label;
        bool have_label, labels_differ;
    };
    auto start_range = [] {
        Range r{};
        for (int c = 0; c < 4; ++c) {
            r.lo[c] = std::numeric_limits<float>::infinity();
            r.hi[c] = -std::numeric_limits<float>::infinity();
        }
        return r;
    };
    auto add_samples = [&](Range& r, std::int32_t first, int n) {
        for (int i = 0; i < n; ++i) {
            const auto s = static_cast<std::size_t>(first + i);
            const float* v = ctx.block.rgba(s);
            for (int c = 0; c < 4; ++c) {
                r.lo[c] = std::min(r.lo[c], v[c]);
                r.hi[c] = std::max(r.hi[c], v[c]);
            }
            if (settings_.refine_on_labels) {
                const std::uint32_t l = ctx.block.tag(s);
                if (r.have_label && l != r.label) r.labels_differ = true;
                r.label = l;
                r.have_label = true;
            }
        }
    };
    auto exceeds = [&](const Range& r) {
        for (int c = 0; c < 4; ++c)
            if (r.hi[c] - r.lo[c] > settings_.contrast[c]) return true;
        return r.labels_differ;
    };

    // Coarse levels: a quadtree over the lattice; a cell splits when its corners differ.
    if (min < 0) {
        struct Cell {
            int x0, y0, x1, y1;
        };
        auto intersects = [&](const Cell& c) {
            return c.x0 <= zone.x1 - 1 && c.x1 >= zone.x0 && c.y0 <= zone.y1 - 1 && c.y1 >= zone.y0;
        };
        auto cells_of = [&](int k, const Cell& bound, std::vector<Cell>& outv) {
            const std::vector<int>& xs = xs_[static_cast<std::size_t>(k - min)];
            const std::vector<int>& ys = ys_[static_cast<std::size_t>(k - min)];
            // The lattice intervals [v[i], v[i+1]] inside [lo, hi] that overlap the zone's
            // [zlo, zhi]: v is sorted, so the search starts at the first candidate and stops at
            // the first interval past either end (a tile never walks the whole window's lattice).
            auto span = [](const std::vector<int>& v, int lo, int hi, int zlo, int zhi,
                           std::vector<std::pair<int, int>>& s) {
                s.clear();
                if (v.size() == 1) {
                    if (v[0] >= lo && v[0] <= hi && v[0] >= zlo && v[0] <= zhi)
                        s.push_back({v[0], v[0]});
                    return;
                }
                const auto first = [&](int value) {
                    return static_cast<std::size_t>(std::lower_bound(v.begin(), v.end(), value) -
                                                    v.begin());
                };
                const std::size_t by_zone = first(zlo);
                std::size_t i = std::max(first(lo), by_zone > 0 ? by_zone - 1 : 0);
                for (; i + 1 < v.size() && v[i] <= zhi && v[i + 1] <= hi; ++i)
                    s.push_back({v[i], v[i + 1]});
            };
            std::vector<std::pair<int, int>> sx, sy;
            span(xs, bound.x0, bound.x1, zone.x0, zone.x1 - 1, sx);
            span(ys, bound.y0, bound.y1, zone.y0, zone.y1 - 1, sy);
            for (auto [y0, y1] : sy)
                for (auto [x0, x1] : sx) {
                    const Cell c{x0, y0, x1, y1};
                    if (intersects(c)) outv.push_back(c);
                }
        };
        std::vector<Cell> cur, next;
        cells_of(min, {win.x0, win.y0, win.x1 - 1, win.y1 - 1}, cur);
        for (int k = min; !cur.empty(); ++k) {
            for (const Cell& c : cur) {
                for (int y : {c.y0, c.y1})
                    for (int x : {c.x0, c.x1}) {
                        request_set(x, y, 0);
                        std::int8_t& l = ctx.level[ctx.at(x, y)];
                        if (l == kUnsampled) l = kCoarse;
                    }
            }
            flush();
            next.clear();
            for (const Cell& c : cur) {
                bool split = k < max;
                if (split) {
                    Range r = start_range();
                    for (int y : {c.y0, c.y1})
                        for (int x : {c.x0, c.x1})
                            add_samples(r, ctx.set(x, y, 0), 1);
                    split = exceeds(r);
                }
                if (split && k + 1 < 0) {
                    cells_of(k + 1, c, next);
                    continue;
                }
                if (split) {  // level 0: every pixel of the closed cell gets its centre sample
                    for (int y = std::max(c.y0, zone.y0); y <= std::min(c.y1, zone.y1 - 1); ++y)
                        for (int x = std::max(c.x0, zone.x0); x <= std::min(c.x1, zone.x1 - 1);
                             ++x) {
                            request_set(x, y, 0);
                            ctx.level[ctx.at(x, y)] = 0;
                        }
                    continue;
                }
                // A leaf: its half-open pixels (closed at the window's last row and column)
                // bridge from its corners.
                const int xe = c.x1 == win.x1 - 1 ? c.x1 + 1 : c.x1;
                const int ye = c.y1 == win.y1 - 1 ? c.y1 + 1 : c.y1;
                for (int y = std::max(c.y0, zone.y0); y < std::min(std::max(ye, c.y0 + 1), zone.y1);
                     ++y)
                    for (int x = std::max(c.x0, zone.x0);
                         x < std::min(std::max(xe, c.x0 + 1), zone.x1); ++x)
                        ctx.grid.cell[ctx.grid.index(x, y)] = {c.x0, c.y0, c.x1, c.y1};
            }
            flush();
            std::swap(cur, next);
        }
    } else {
        // Every pixel starts at level min: one block of slots, requests written in place.
        const int n = 1 << (2 * min);
        const std::size_t total = static_cast<std::size_t>(zone.width()) * zone.height() * n;
        auto slot = static_cast<std::uint32_t>(ctx.block.append(total));
        ctx.requests.resize(total);
        SampleRequest* req = ctx.requests.data();
        for_each_blocked(zone, [&](int x, int y) {
            ctx.set(x, y, min) = static_cast<std::int32_t>(slot);
            ctx.level[ctx.at(x, y)] = static_cast<std::int8_t>(min);
            for (int i = 0; i < n; ++i) {
                const SamplePosition p = sample_position(x, y, min, i, settings_.pattern);
                *req++ = {p.x, p.y, p.time, slot++};
            }
        });
        flush();
    }

    // Levels >= 0: a pixel refines when its samples, or they and its 4 neighbours' samples
    // at the same level, differ by more than the contrast. Neighbours' sets are computed on
    // demand, so a pixel's level depends only on its neighbourhood's deterministic samples.
    std::vector<std::pair<int, int>> candidates, refine;
    for (int k = std::max(min, 0); k < max; ++k) {
        candidates.clear();
        for_each_blocked(zone, [&](int x, int y) {
            if (ctx.level[ctx.at(x, y)] == k) candidates.push_back({x, y});
        });
        if (candidates.empty()) break;
        static constexpr int kDx[4] = {-1, 1, 0, 0}, kDy[4] = {0, 0, -1, 1};
        for (auto [x, y] : candidates)
            for (int d = 0; d < 4; ++d) {
                const int nx = x + kDx[d], ny = y + kDy[d];
                if (ctx.area.contains(nx, ny)) request_set(nx, ny, k);
            }
        flush();
        refine.clear();
        const int n = 1 << (2 * k);
        for (auto [x, y] : candidates) {
            Range r = start_range();
            add_samples(r, ctx.set(x, y, k), n);
            for (int d = 0; d < 4; ++d) {
                const int nx = x + kDx[d], ny = y + kDy[d];
                if (ctx.area.contains(nx, ny)) add_samples(r, ctx.set(nx, ny, k), n);
            }
            if (exceeds(r)) refine.push_back({x, y});
        }
        for (auto [x, y] : refine) {
            request_set(x, y, k + 1);
            ctx.level[ctx.at(x, y)] = static_cast<std::int8_t>(k + 1);
        }
        flush();
    }

    // Hand the final sets to the resolver.
    for (int y = zone.y0; y < zone.y1; ++y)
        for (int x = zone.x0; x < zone.x1; ++x) {
            const std::int8_t l = ctx.level[ctx.at(x, y)];
            if (l == kUnsampled) continue;
            const int k = std::max<int>(l, 0);
            const std::size_t gi = ctx.grid.index(x, y);
            ctx.grid.begin[gi] = static_cast<std::uint32_t>(ctx.set(x, y, k));
            ctx.grid.count[gi] = 1u << (2 * k);
        }
    for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x) {
            const std::uint32_t c = ctx.grid.count[ctx.grid.index(x, y)];
            ctx.final_samples += c;
            if (counts) (*counts)[static_cast<std::size_t>(y) * camera_.width() + x] = c;
        }
    if (out) {
        const auto resolve_start = std::chrono::steady_clock::now();
        resolver_.resolve(ctx.grid, ctx.block, tile, pad_, *out, ctx.scratch);
        ctx.resolve_seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - resolve_start).count();
    }
}

FrameStats FrameRenderer::render(fb::FrameBufferSet& out,
                                 const std::function<void(int, int)>& progress,
                                 const fb::PixelRect* region) const {
    const auto start = std::chrono::steady_clock::now();
    fb::PixelRect win = settings_.window;
    if (region)
        win = {std::max(win.x0, region->x0), std::max(win.y0, region->y0),
               std::min(win.x1, region->x1), std::min(win.y1, region->y1)};
    // Fewer pixels per tile at high sample counts keeps a tile's samples in cache.
    int ts = settings_.tile_size;
    if (settings_.max_level >= 3) ts = std::max(8, ts / 2);
    std::vector<fb::PixelRect> tiles;
    for (int y = win.y0; y < win.y1; y += ts)
        for (int x = win.x0; x < win.x1; x += ts)
            tiles.push_back({x, y, std::min(x + ts, win.x1), std::min(y + ts, win.y1)});
    const fb::SampleChannels channels = plan_.channels();
    tbb::enumerable_thread_specific<Tile> contexts;
    std::atomic<int> done{0};
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, tiles.size(), 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
            Tile& ctx = contexts.local();
            if (!ctx.configured) {
                ctx.block.configure(channels, plan_);
                ctx.configured = true;
            }
            for (std::size_t t = r.begin(); t != r.end(); ++t) {
                const auto tile_start = std::chrono::steady_clock::now();
                render_tile(tiles[t], ctx, &out, nullptr);
                ctx.tile_seconds +=
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - tile_start)
                        .count();
                const int d = ++done;
                if (progress) progress(d, static_cast<int>(tiles.size()));
            }
        },
        tbb::simple_partitioner());
    FrameStats stats;
    for (const Tile& ctx : contexts) {
        stats.samples += ctx.samples;
        stats.final_samples += ctx.final_samples;
        stats.rays.primary += ctx.counters.primary;
        stats.rays.shadow += ctx.counters.shadow;
        stats.tile_seconds += ctx.tile_seconds;
        stats.resolve_seconds += ctx.resolve_seconds;
    }
    stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return stats;
}

std::vector<std::uint32_t> FrameRenderer::sample_counts() const {
    std::vector<std::uint32_t> counts(static_cast<std::size_t>(camera_.width()) * camera_.height(),
                                      0);
    const fb::PixelRect& win = settings_.window;
    const int ts = settings_.tile_size;
    Tile ctx;
    ctx.block.configure(plan_.channels(), plan_);
    for (int y = win.y0; y < win.y1; y += ts)
        for (int x = win.x0; x < win.x1; x += ts)
            render_tile({x, y, std::min(x + ts, win.x1), std::min(y + ts, win.y1)}, ctx, nullptr,
                        &counts);
    return counts;
}

}  // namespace fbtrace::render
