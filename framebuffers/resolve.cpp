// Resolve: mental ray's sample-to-pixel rules (SPEC.md §1) and padding of unsampled pixels.
#include "framebuffers/resolve.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fbtrace::fb {
namespace {

bool is_null(const float* v) {
    return v[0] == 0.0f && v[1] == 0.0f && v[2] == 0.0f;
}

// The majority object of a pixel (SPEC.md §1 "coverage"): the non-zero label with the most
// samples; ties go to the smaller mean depth, then to the smaller label.
struct Majority {
    std::uint32_t label = 0;
    float coverage = 0.0f;
};

Majority find_majority(const SampleBlock& block, std::uint32_t begin, std::uint32_t count,
                       std::vector<ResolveScratch::LabelCount>& labels) {
    labels.clear();
    const bool have_z = block.channels().z;
    for (std::uint32_t i = begin; i < begin + count; ++i) {
        const std::uint32_t label = block.tag(i);
        if (label == 0) continue;
        auto it = std::find_if(labels.begin(), labels.end(),
                               [label](const auto& l) { return l.label == label; });
        if (it == labels.end()) {
            labels.push_back({label, 0, 0.0});
            it = labels.end() - 1;
        }
        ++it->count;
        if (have_z) it->depth_sum += block.z(i);
    }
    Majority best;
    if (labels.empty()) return best;
    const ResolveScratch::LabelCount* win = &labels[0];
    for (const auto& l : labels) {
        if (l.count != win->count) {
            if (l.count > win->count) win = &l;
            continue;
        }
        // Equal counts: compare mean depths exactly (same count, so compare sums).
        if (l.depth_sum != win->depth_sum) {
            if (l.depth_sum < win->depth_sum) win = &l;
        } else if (l.label < win->label) {
            win = &l;
        }
    }
    best.label = win->label;
    best.coverage = static_cast<float>(win->count) / static_cast<float>(count);
    return best;
}

}  // namespace

PixelRect expand(const PixelRect& r, int n, int w, int h) {
    return {std::max(0, r.x0 - n), std::max(0, r.y0 - n), std::min(w, r.x1 + n),
            std::min(h, r.y1 + n)};
}

void PixelGrid::reset(const PixelRect& r) {
    rect = r;
    const std::size_t n =
        static_cast<std::size_t>(r.width()) * static_cast<std::size_t>(r.height());
    begin.assign(n, 0);
    count.assign(n, 0);
    cell.assign(n, LatticeCell{});
}

Resolver::Resolver(const Plan& plan) : plan_(plan), filter_(plan.filter) {}

void Resolver::resolve(const PixelGrid& grid, const SampleBlock& block, const PixelRect& tile,
                       int pad, FrameBufferSet& out, ResolveScratch& scratch) const {
    if (pad == 0) {
        const Target target{&out, 0, 0};
        for (int y = tile.y0; y < tile.y1; ++y)
            for (int x = tile.x0; x < tile.x1; ++x)
                if (grid.count[grid.index(x, y)] > 0)
                    resolve_sampled(grid, block, x, y, target, scratch);
        return;
    }
    // Unsampled pixels copy or bridge from sampled pixels up to `pad` away: resolve those
    // into a zone buffer first.
    const PixelRect zone = expand(tile, pad, out.width(), out.height());
    if (scratch.zone.width() != zone.width() || scratch.zone.height() != zone.height() ||
        scratch.zone.planes().size() != out.planes().size())
        scratch.zone = FrameBufferSet(plan_, zone.width(), zone.height());
    scratch.zone_rect = zone;
    scratch.sampled.assign(static_cast<std::size_t>(zone.width()) * zone.height(), 0);
    const Target target{&scratch.zone, zone.x0, zone.y0};
    for (int y = zone.y0; y < zone.y1; ++y) {
        for (int x = zone.x0; x < zone.x1; ++x) {
            if (!grid.rect.contains(x, y) || grid.count[grid.index(x, y)] == 0) continue;
            resolve_sampled(grid, block, x, y, target, scratch);
            scratch.sampled[static_cast<std::size_t>(y - zone.y0) * zone.width() + (x - zone.x0)] =
                1;
        }
    }
    const int zw = zone.width();
    for (int y = tile.y0; y < tile.y1; ++y) {
        for (int x = tile.x0; x < tile.x1; ++x) {
            const std::size_t zi = static_cast<std::size_t>(y - zone.y0) * zw + (x - zone.x0);
            if (scratch.sampled[zi]) {
                for (std::size_t p = 0; p < out.planes().size(); ++p) {
                    const Plane& src = scratch.zone.planes()[p];
                    Plane& dst = out.planes()[p];
                    const std::size_t s = src.index(zw, x - zone.x0, y - zone.y0);
                    const std::size_t d = dst.index(out.width(), x, y);
                    for (int c = 0; c < dst.components; ++c) {
                        if (dst.integer)
                            dst.u[d + c] = src.u[s + c];
                        else
                            dst.f[d + c] = src.f[s + c];
                    }
                }
            } else {
                pad_pixel(scratch, x, y, grid.cell[grid.index(x, y)], out);
            }
        }
    }
}

void Resolver::resolve_sampled(const PixelGrid& grid, const SampleBlock& block, int x, int y,
                               const Target& target, ResolveScratch& scratch) const {
    const std::size_t gi = grid.index(x, y);
    const std::uint32_t begin = grid.begin[gi];
    const std::uint32_t count = grid.count[gi];
    const std::uint32_t last = begin + count - 1;
    FrameBufferSet& set = *target.set;
    const int tx = x - target.origin_x;
    const int ty = y - target.origin_y;

    if (count == 1 && filter_.is_pixel_box()) {
        resolve_single(block, begin, set.planes(), set.width(), tx, ty);
        return;
    }

    Majority major;
    const bool coverage = plan_.planned(BufferId::kCoverage);
    if (coverage) major = find_majority(block, begin, count, scratch.labels);
    // mental ray's guarantee: with coverage, `-` values come from the majority object.
    const bool coupled = coverage && major.label != 0;
    auto in_major = [&](std::uint32_t i) { return !coupled || block.tag(i) == major.label; };

    // Filtered average of `comps` floats per sample read by `get`.
    auto filtered = [&](int comps, auto get, float* result) {
        double sum[4] = {0, 0, 0, 0};
        double wsum = 0;
        double wabs = 0;
        if (!filter_.is_pixel_box()) {
            const int h = filter_.halo();
            const float cx = static_cast<float>(x) + 0.5f;
            const float cy = static_cast<float>(y) + 0.5f;
            const int y0 = std::max(grid.rect.y0, y - h), y1 = std::min(grid.rect.y1, y + h + 1);
            const int x0 = std::max(grid.rect.x0, x - h), x1 = std::min(grid.rect.x1, x + h + 1);
            for (int ny = y0; ny < y1; ++ny) {
                for (int nx = x0; nx < x1; ++nx) {
                    const std::size_t ni = grid.index(nx, ny);
                    const std::uint32_t b = grid.begin[ni], e = b + grid.count[ni];
                    for (std::uint32_t i = b; i < e; ++i) {
                        const float w = filter_.weight(block.x(i) - cx, block.y(i) - cy);
                        if (w == 0.0f) continue;
                        const float* v = get(i);
                        for (int c = 0; c < comps; ++c)
                            sum[c] += static_cast<double>(w) * v[c];
                        wsum += w;
                        wabs += std::fabs(w);
                    }
                }
            }
        }
        // A weight sum near zero (negative lobes cancelling, or no sample inside the
        // support): fall back to the pixel's own plain average.
        if (filter_.is_pixel_box() || wsum <= 1e-4 * wabs || wsum <= 0.0) {
            for (int c = 0; c < comps; ++c)
                sum[c] = 0;
            for (std::uint32_t i = begin; i <= last; ++i) {
                const float* v = get(i);
                for (int c = 0; c < comps; ++c)
                    sum[c] += v[c];
            }
            wsum = count;
        }
        for (int c = 0; c < comps; ++c)
            result[c] = static_cast<float>(sum[c] / wsum);
    };

    for (Plane& plane : set.planes()) {
        const std::size_t o = plane.index(set.width(), tx, ty);
        const bool plus = plane.mode == Interp::kInterpolate;
        switch (plane.buffer) {
            case BufferId::kRgba: {
                if (plus) {
                    filtered(
                        4, [&](std::uint32_t i) { return block.rgba(i); }, &plane.f[o]);
                } else {
                    const float* v = block.rgba(last);
                    std::copy(v, v + 4, &plane.f[o]);
                }
                break;
            }
            case BufferId::kZ: {
                float result = 0.0f;
                if (plus) {
                    double sum = 0;
                    std::uint32_t hits = 0;
                    for (std::uint32_t i = begin; i <= last; ++i)
                        if (block.z(i) > 0.0f) {
                            sum += block.z(i);
                            ++hits;
                        }
                    if (hits) result = static_cast<float>(sum / hits);
                } else {
                    float best = std::numeric_limits<float>::infinity();
                    for (std::uint32_t i = begin; i <= last; ++i)
                        if (block.z(i) > 0.0f && in_major(i)) best = std::min(best, block.z(i));
                    if (best != std::numeric_limits<float>::infinity()) result = best;
                }
                plane.f[o] = result;
                break;
            }
            case BufferId::kN: {
                float* r = &plane.f[o];
                r[0] = r[1] = r[2] = 0.0f;
                const float* last_non_null = nullptr;
                for (std::uint32_t i = begin; i <= last; ++i)
                    if (!is_null(block.n(i)) && in_major(i)) last_non_null = block.n(i);
                if (plus) {
                    double s[3] = {0, 0, 0};
                    std::uint32_t k = 0;
                    const float* last_any = nullptr;
                    for (std::uint32_t i = begin; i <= last; ++i) {
                        const float* v = block.n(i);
                        if (is_null(v)) continue;
                        for (int c = 0; c < 3; ++c)
                            s[c] += v[c];
                        last_any = v;
                        ++k;
                    }
                    const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
                    if (k == 1) {  // a lone normal is already unit: keep its bits
                        std::copy(last_any, last_any + 3, r);
                    } else if (k > 0 && len >= 1e-6 * k) {
                        for (int c = 0; c < 3; ++c)
                            r[c] = static_cast<float>(s[c] / len);
                    } else if (last_any) {  // cancelled: the last non-null normal (ours)
                        std::copy(last_any, last_any + 3, r);
                    }
                } else if (last_non_null) {
                    std::copy(last_non_null, last_non_null + 3, r);
                }
                break;
            }
            case BufferId::kM: {
                float* r = &plane.f[o];
                if (plus) {
                    double s[3] = {0, 0, 0};
                    std::uint32_t k = 0;
                    for (std::uint32_t i = begin; i <= last; ++i) {
                        const float* v = block.m(i);
                        if (is_null(v)) continue;
                        for (int c = 0; c < 3; ++c)
                            s[c] += v[c];
                        ++k;
                    }
                    for (int c = 0; c < 3; ++c)
                        r[c] = k ? static_cast<float>(s[c] / k) : 0.0f;
                } else {
                    std::uint32_t pick = last;
                    if (coupled)
                        for (std::uint32_t i = begin; i <= last; ++i)
                            if (block.tag(i) == major.label) pick = i;
                    std::copy(block.m(pick), block.m(pick) + 3, r);
                }
                break;
            }
            case BufferId::kTag: {
                std::uint32_t result = 0;
                if (plus) {
                    for (std::uint32_t i = begin; i <= last; ++i)
                        result = std::max(result, block.tag(i));
                } else {
                    result = coupled ? major.label : block.tag(last);
                }
                plane.u[o] = result;
                break;
            }
            case BufferId::kCoverage:
                plane.f[o] = major.coverage;
                break;
            default: {  // user buffers fb0..fb7
                const int b = user_index(plane.buffer);
                if (plan_.user[b].content == UserContent::kSamples) {
                    if (plane.integer) {
                        plane.u[o] = count;
                    } else {
                        for (int c = 0; c < plane.components; ++c)
                            plane.f[o + c] = c == 0 ? static_cast<float>(count) : 0.0f;
                    }
                    break;
                }
                if (plane.integer) {
                    std::uint32_t result = 0;
                    if (plus)
                        for (std::uint32_t i = begin; i <= last; ++i)
                            result = std::max(result, block.user_u(b, i));
                    else
                        result = block.user_u(b, last);
                    plane.u[o] = result;
                } else if (plus) {
                    filtered(
                        plane.components, [&](std::uint32_t i) { return block.user(b, i); },
                        &plane.f[o]);
                } else {
                    const float* v = block.user(b, last);
                    std::copy(v, v + plane.components, &plane.f[o]);
                }
                break;
            }
        }
    }
}

// One sample and a box no wider than the pixel: every rule of SPEC.md §1 gives the sample.
void Resolver::resolve_single(const SampleBlock& block, std::uint32_t i, std::vector<Plane>& planes,
                              int width, int tx, int ty) const {
    for (Plane& plane : planes) {
        const std::size_t o = plane.index(width, tx, ty);
        switch (plane.buffer) {
            case BufferId::kRgba:
                std::copy(block.rgba(i), block.rgba(i) + 4, &plane.f[o]);
                break;
            case BufferId::kZ:
                plane.f[o] = block.z(i);
                break;
            case BufferId::kN:
                std::copy(block.n(i), block.n(i) + 3, &plane.f[o]);
                break;
            case BufferId::kM:
                std::copy(block.m(i), block.m(i) + 3, &plane.f[o]);
                break;
            case BufferId::kTag:
                plane.u[o] = block.tag(i);
                break;
            case BufferId::kCoverage:
                plane.f[o] = block.tag(i) != 0 ? 1.0f : 0.0f;
                break;
            default: {
                const int b = user_index(plane.buffer);
                if (plan_.user[b].content == UserContent::kSamples) {
                    if (plane.integer) {
                        plane.u[o] = 1;
                    } else {
                        for (int c = 0; c < plane.components; ++c)
                            plane.f[o + c] = c == 0 ? 1.0f : 0.0f;
                    }
                } else if (plane.integer) {
                    plane.u[o] = block.user_u(b, i);
                } else {
                    std::copy(block.user(b, i), block.user(b, i) + plane.components, &plane.f[o]);
                }
                break;
            }
        }
    }
}

void Resolver::pad_pixel(const ResolveScratch& scratch, int x, int y, const LatticeCell& cell,
                         FrameBufferSet& out) const {
    const PixelRect& zone = scratch.zone_rect;
    const int zw = zone.width();
    auto sampled = [&](int sx, int sy) {
        return zone.contains(sx, sy) &&
               scratch.sampled[static_cast<std::size_t>(sy - zone.y0) * zw + (sx - zone.x0)] != 0;
    };
    // Nearest sampled pixel by centre distance; ties: lower row first, then lower column.
    int nx = -1, ny = -1;
    long best = std::numeric_limits<long>::max();
    const int reach = std::max(zone.width(), zone.height());
    for (int r = 0; r <= reach; ++r) {
        if (static_cast<long>(r) * r > best) break;  // no pixel of this ring can be closer
        for (int sy = y - r; sy <= y + r; ++sy) {
            for (int sx = x - r; sx <= x + r; ++sx) {
                if (std::max(std::abs(sx - x), std::abs(sy - y)) != r || !sampled(sx, sy)) continue;
                const long d =
                    static_cast<long>(sx - x) * (sx - x) + static_cast<long>(sy - y) * (sy - y);
                if (d < best || (d == best && (sy < ny || (sy == ny && sx < nx)))) {
                    best = d;
                    nx = sx;
                    ny = sy;
                }
            }
        }
    }
    if (nx < 0) return;  // nothing sampled nearby: the pixel stays empty

    // Bilinear weights over the lattice cell's corners (used by `+` planes).
    struct Corner {
        int x, y;
        double w;
    };
    Corner corners[4];
    int ncorners = 0;
    {
        const double fx = cell.x1 > cell.x0 ? double(x - cell.x0) / (cell.x1 - cell.x0) : 0.0;
        const double fy = cell.y1 > cell.y0 ? double(y - cell.y0) / (cell.y1 - cell.y0) : 0.0;
        const Corner all[4] = {{cell.x0, cell.y0, (1 - fx) * (1 - fy)},
                               {cell.x1, cell.y0, fx * (1 - fy)},
                               {cell.x0, cell.y1, (1 - fx) * fy},
                               {cell.x1, cell.y1, fx * fy}};
        for (const Corner& c : all)
            if (c.w > 0.0 && sampled(c.x, c.y)) corners[ncorners++] = c;
    }

    for (std::size_t p = 0; p < out.planes().size(); ++p) {
        const Plane& src = scratch.zone.planes()[p];
        Plane& dst = out.planes()[p];
        const std::size_t d = dst.index(out.width(), x, y);
        const std::size_t near = src.index(zw, nx - zone.x0, ny - zone.y0);
        auto copy_nearest = [&] {
            for (int c = 0; c < dst.components; ++c) {
                if (dst.integer)
                    dst.u[d + c] = src.u[near + c];
                else
                    dst.f[d + c] = src.f[near + c];
            }
        };
        if (dst.mode == Interp::kLast || dst.buffer == BufferId::kCoverage || ncorners == 0) {
            copy_nearest();
            continue;
        }
        auto at = [&](const Corner& c) { return src.index(zw, c.x - zone.x0, c.y - zone.y0); };
        if (dst.integer) {  // interpolating labels means the maximum label
            std::uint32_t m = 0;
            for (int k = 0; k < ncorners; ++k)
                m = std::max(m, src.u[at(corners[k])]);
            dst.u[d] = m;
            continue;
        }
        // Exclusions as in the per-pixel rules: no-hit depths and null vectors do not count.
        auto excluded = [&](std::size_t i) {
            if (dst.buffer == BufferId::kZ) return src.f[i] <= 0.0f;
            if (dst.buffer == BufferId::kN || dst.buffer == BufferId::kM) return is_null(&src.f[i]);
            return false;
        };
        double sum[4] = {0, 0, 0, 0};
        double wsum = 0;
        for (int k = 0; k < ncorners; ++k) {
            const std::size_t i = at(corners[k]);
            if (excluded(i)) continue;
            for (int c = 0; c < dst.components; ++c)
                sum[c] += corners[k].w * src.f[i + c];
            wsum += corners[k].w;
        }
        if (wsum <= 0.0) {
            for (int c = 0; c < dst.components; ++c)
                dst.f[d + c] = 0.0f;
            continue;
        }
        for (int c = 0; c < dst.components; ++c)
            dst.f[d + c] = static_cast<float>(sum[c] / wsum);
        if (dst.buffer == BufferId::kN) {
            const double len = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
            if (len >= 1e-6 * wsum) {
                for (int c = 0; c < 3; ++c)
                    dst.f[d + c] = static_cast<float>(sum[c] / len);
            } else {
                copy_nearest();
            }
        }
    }
}

}  // namespace fbtrace::fb
