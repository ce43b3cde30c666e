// Resolve: mental ray's sample-to-pixel rules (SPEC.md §1) and padding of unsampled pixels.
#include "framebuffers/resolve.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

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

// SPEC.md §1 rules over the samples [b, b + n) of one pixel. `major` is the majority label
// when coverage is planned (0: none); the `-` rules are coupled to it.
float lowest_depth(const SampleBlock& block, std::uint32_t b, std::uint32_t n,
                   std::uint32_t major) {
    float best = std::numeric_limits<float>::infinity();
    for (std::uint32_t i = b; i < b + n; ++i)
        if (block.z(i) > 0.0f && (major == 0 || block.tag(i) == major))
            best = std::min(best, block.z(i));
    return best == std::numeric_limits<float>::infinity() ? 0.0f : best;
}

float average_depth(const SampleBlock& block, std::uint32_t b, std::uint32_t n) {
    double sum = 0;
    std::uint32_t hits = 0;
    for (std::uint32_t i = b; i < b + n; ++i)
        if (block.z(i) > 0.0f) {
            sum += block.z(i);
            ++hits;
        }
    return hits ? static_cast<float>(sum / hits) : 0.0f;
}

void last_normal(const SampleBlock& block, std::uint32_t b, std::uint32_t n, std::uint32_t major,
                 float* r) {
    r[0] = r[1] = r[2] = 0.0f;
    for (std::uint32_t i = b + n; i-- > b;)
        if (!is_null(block.n(i)) && (major == 0 || block.tag(i) == major)) {
            std::copy(block.n(i), block.n(i) + 3, r);
            return;
        }
}

// The average of the non-null normals, renormalised; a lone normal keeps its bits; if they
// cancel (length below 1e-6 per normal) the last non-null normal (ours).
void average_normal(const SampleBlock& block, std::uint32_t b, std::uint32_t n, float* r) {
    double s[3] = {0, 0, 0};
    std::uint32_t k = 0;
    const float* last_any = nullptr;
    for (std::uint32_t i = b; i < b + n; ++i) {
        const float* v = block.n(i);
        if (is_null(v)) continue;
        for (int c = 0; c < 3; ++c)
            s[c] += v[c];
        last_any = v;
        ++k;
    }
    r[0] = r[1] = r[2] = 0.0f;
    if (!last_any) return;
    const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    if (k == 1 || len < 1e-6 * k) {
        std::copy(last_any, last_any + 3, r);
        return;
    }
    for (int c = 0; c < 3; ++c)
        r[c] = static_cast<float>(s[c] / len);
}

void last_motion(const SampleBlock& block, std::uint32_t b, std::uint32_t n, std::uint32_t major,
                 float* r) {
    std::uint32_t pick = b + n - 1;
    if (major != 0)
        for (std::uint32_t i = b; i < b + n; ++i)
            if (block.tag(i) == major) pick = i;
    std::copy(block.m(pick), block.m(pick) + 3, r);
}

void average_motion(const SampleBlock& block, std::uint32_t b, std::uint32_t n, float* r) {
    double s[3] = {0, 0, 0};
    std::uint32_t k = 0;
    for (std::uint32_t i = b; i < b + n; ++i) {
        const float* v = block.m(i);
        if (is_null(v)) continue;
        for (int c = 0; c < 3; ++c)
            s[c] += v[c];
        ++k;
    }
    for (int c = 0; c < 3; ++c)
        r[c] = k ? static_cast<float>(s[c] / k) : 0.0f;
}

}  // namespace

PixelRect expand(const PixelRect& r, int n, int w, int h) {
    return {std::max(0, r.x0 - n), std::max(0, r.y0 - n), std::min(w, r.x1 + n),
            std::min(h, r.y1 + n)};
}

void PixelGrid::reset(const PixelRect& r, bool with_cells) {
    rect = r;
    const std::size_t n =
        static_cast<std::size_t>(r.width()) * static_cast<std::size_t>(r.height());
    begin.resize(n);  // read only where count > 0
    count.assign(n, 0);
    if (with_cells) cell.assign(n, LatticeCell{});
}

Resolver::Resolver(const Plan& plan) : plan_(plan), filter_(plan.filter) {}

void Resolver::resolve(const PixelGrid& grid, const SampleBlock& block, const PixelRect& tile,
                       int pad, FrameBufferSet& out, ResolveScratch& scratch) const {
    if (pad == 0) {
        resolve_region(grid, block, tile, {&out, 0, 0}, scratch);
        return;
    }
    // Unsampled pixels copy or bridge from sampled pixels up to `pad` away: resolve those
    // into a zone buffer first.
    const PixelRect zone = expand(tile, pad, out.width(), out.height());
    if (scratch.zone.width() != zone.width() || scratch.zone.height() != zone.height() ||
        scratch.zone.planes().size() != out.planes().size())
        scratch.zone = FrameBufferSet(plan_, zone.width(), zone.height());
    scratch.zone_rect = zone;
    const int zw = zone.width();
    scratch.sampled.assign(static_cast<std::size_t>(zw) * zone.height(), 0);
    const PixelRect inner{std::max(zone.x0, grid.rect.x0), std::max(zone.y0, grid.rect.y0),
                          std::min(zone.x1, grid.rect.x1), std::min(zone.y1, grid.rect.y1)};
    for (int y = inner.y0; y < inner.y1; ++y)
        for (int x = inner.x0; x < inner.x1; ++x)
            if (grid.count[grid.index(x, y)] > 0)
                scratch.sampled[static_cast<std::size_t>(y - zone.y0) * zw + (x - zone.x0)] = 1;
    resolve_region(grid, block, inner, {&scratch.zone, zone.x0, zone.y0}, scratch);
    for (int y = tile.y0; y < tile.y1; ++y) {
        for (int x = tile.x0; x < tile.x1; ++x) {
            const std::size_t zi = static_cast<std::size_t>(y - zone.y0) * zw + (x - zone.x0);
            if (!scratch.sampled[zi]) {
                pad_pixel(scratch, x, y, grid.cell[grid.index(x, y)], out);
                continue;
            }
            for (std::size_t p = 0; p < out.planes().size(); ++p) {
                const Plane& src = scratch.zone.planes()[p];
                Plane& dst = out.planes()[p];
                const std::size_t si = src.index(zw, x - zone.x0, y - zone.y0);
                const std::size_t di = dst.index(out.width(), x, y);
                for (int c = 0; c < dst.components; ++c) {
                    if (dst.integer)
                        dst.u[di + c] = src.u[si + c];
                    else
                        dst.f[di + c] = src.f[si + c];
                }
            }
        }
    }
}

template <class Comps, class Get>
void Resolver::splat(const PixelGrid& grid, const SampleBlock& block, const PixelRect& region,
                     Comps, Get get, ResolveScratch& scratch) const {
    constexpr int comps = Comps::value;
    constexpr int stride = comps + 2;
    const int h = filter_.halo();
    const int rw = region.width();
    const PixelRect src{
        std::max(grid.rect.x0, region.x0 - h), std::max(grid.rect.y0, region.y0 - h),
        std::min(grid.rect.x1, region.x1 + h), std::min(grid.rect.y1, region.y1 + h)};
    std::vector<float>& wx = scratch.filter_wx;
    std::vector<float>& wy = scratch.filter_wy;
    wx.resize(static_cast<std::size_t>(2 * h + 1));
    wy.resize(static_cast<std::size_t>(2 * h + 1));
    double* __restrict acc = scratch.filter_sums.data();
    for (int qy = src.y0; qy < src.y1; ++qy) {
        const int py0 = std::max(region.y0, qy - h), py1 = std::min(region.y1, qy + h + 1);
        for (int qx = src.x0; qx < src.x1; ++qx) {
            const int px0 = std::max(region.x0, qx - h), px1 = std::min(region.x1, qx + h + 1);
            const std::size_t qi = grid.index(qx, qy);
            const std::uint32_t b = grid.begin[qi], e = b + grid.count[qi];
            for (std::uint32_t i = b; i < e; ++i) {
                for (int py = py0; py < py1; ++py)
                    wy[static_cast<std::size_t>(py - py0)] =
                        filter_.weight_1d_y(block.y(i) - (static_cast<float>(py) + 0.5f));
                for (int px = px0; px < px1; ++px)
                    wx[static_cast<std::size_t>(px - px0)] =
                        filter_.weight_1d_x(block.x(i) - (static_cast<float>(px) + 0.5f));
                double v[comps];
                const float* sv = get(i);
                for (int c = 0; c < comps; ++c)
                    v[c] = sv[c];
                for (int py = py0; py < py1; ++py) {
                    const float wyv = wy[static_cast<std::size_t>(py - py0)];
                    if (wyv == 0.0f) continue;
                    double* __restrict row = acc + (static_cast<std::size_t>(py - region.y0) *
                                                        static_cast<std::size_t>(rw) +
                                                    static_cast<std::size_t>(px0 - region.x0)) *
                                                       stride;
                    for (int px = px0; px < px1; ++px, row += stride) {
                        const float w = wx[static_cast<std::size_t>(px - px0)] * wyv;
                        if (w == 0.0f) continue;
                        const double dw = w;
                        for (int c = 0; c < comps; ++c)
                            row[c] += dw * v[c];
                        row[comps] += dw;
                        row[comps + 1] += std::fabs(dw);
                    }
                }
            }
        }
    }
}

void Resolver::resolve_region(const PixelGrid& grid, const SampleBlock& block,
                              const PixelRect& region, const Target& target,
                              ResolveScratch& scratch) const {
    FrameBufferSet& set = *target.set;
    const int rw = region.width();
    auto region_index = [&](int x, int y) {
        return static_cast<std::size_t>(y - region.y0) * static_cast<std::size_t>(rw) +
               static_cast<std::size_t>(x - region.x0);
    };
    // The majority object of every pixel, once, for coverage and the coupled `-` buffers.
    const bool coverage = plan_.planned(BufferId::kCoverage);
    if (coverage) {
        scratch.majority.assign(static_cast<std::size_t>(rw) * region.height(), {});
        for (int y = region.y0; y < region.y1; ++y)
            for (int x = region.x0; x < region.x1; ++x) {
                const std::size_t gi = grid.index(x, y);
                if (grid.count[gi] == 0) continue;
                const Majority m =
                    find_majority(block, grid.begin[gi], grid.count[gi], scratch.labels);
                scratch.majority[region_index(x, y)] = {m.label, m.coverage};
            }
    }
    using u32 = std::uint32_t;
    // Visits every sampled pixel of the region:
    // fn(x, y, first sample, sample count, plane offset, majority label or 0).
    auto each = [&](const Plane& plane, auto&& fn) {
        const std::size_t comps = static_cast<std::size_t>(plane.components);
        for (int y = region.y0; y < region.y1; ++y) {
            const std::size_t g0 = grid.index(region.x0, y);
            const std::uint32_t* count = &grid.count[g0];
            const std::uint32_t* begin = &grid.begin[g0];
            const ResolveScratch::PixelMajority* major =
                coverage ? &scratch.majority[region_index(region.x0, y)] : nullptr;
            std::size_t o =
                plane.index(set.width(), region.x0 - target.origin_x, y - target.origin_y);
            for (int x = region.x0, k = 0; x < region.x1; ++x, ++k, o += comps) {
                if (count[k] == 0) continue;
                fn(x, y, begin[k], count[k], o, major ? major[k].label : 0u);
            }
        }
    };
    // Filtered average of `comps` floats per sample read by `get`.
    // The filtered average of the `comps` floats per sample that `get` reads, into `plane`
    // for every sampled pixel of the region. Each sample is splatted into the pixels whose
    // support holds it, visiting source pixels in raster order and their samples in order:
    // every pixel then sums its contributions in the same order as a per-pixel gather would,
    // so the result does not depend on how the image is cut into tiles. A weight sum near zero
    // (negative lobes cancelling, or no sample inside the support) falls back to the pixel's
    // own plain average.
    auto filter_plane = [&](Plane& plane, int comps, auto get) {
        const int stride = comps + 2;  // components, weight sum, sum of |weight|
        const std::size_t n = static_cast<std::size_t>(rw) * region.height();
        std::vector<double>& acc = scratch.filter_sums;
        if (!filter_.is_pixel_box()) {
            acc.assign(n * static_cast<std::size_t>(stride), 0.0);
            switch (comps) {
                case 1:
                    splat(grid, block, region, std::integral_constant<int, 1>{}, get, scratch);
                    break;
                case 2:
                    splat(grid, block, region, std::integral_constant<int, 2>{}, get, scratch);
                    break;
                case 3:
                    splat(grid, block, region, std::integral_constant<int, 3>{}, get, scratch);
                    break;
                default:
                    splat(grid, block, region, std::integral_constant<int, 4>{}, get, scratch);
                    break;
            }
        }
        each(plane, [&](int x, int y, u32 begin, u32 count, std::size_t o, u32) {
            float* result = &plane.f[o];
            if (!filter_.is_pixel_box()) {
                const double* a = &acc[region_index(x, y) * static_cast<std::size_t>(stride)];
                const double wsum = a[comps];
                if (wsum > 1e-4 * a[comps + 1] && wsum > 0.0) {
                    for (int c = 0; c < comps; ++c)
                        result[c] = static_cast<float>(a[c] / wsum);
                    return;
                }
            }
            if (count == 1) {  // the sample is the pixel
                const float* v = get(begin);
                std::copy(v, v + comps, result);
                return;
            }
            double sum[4] = {0, 0, 0, 0};
            for (u32 i = begin; i < begin + count; ++i) {
                const float* v = get(i);
                for (int c = 0; c < comps; ++c)
                    sum[c] += v[c];
            }
            for (int c = 0; c < comps; ++c)
                result[c] = static_cast<float>(sum[c] / count);
        });
    };

    for (Plane& plane : set.planes()) {
        const bool plus = plane.mode == Interp::kInterpolate;
        switch (plane.buffer) {
            case BufferId::kRgba:
                if (plus) {
                    filter_plane(plane, 4, [&](u32 i) { return block.rgba(i); });
                } else {
                    each(plane, [&](int, int, u32 b, u32 n, std::size_t o, u32) {
                        const float* v = block.rgba(b + n - 1);
                        std::copy(v, v + 4, &plane.f[o]);
                    });
                }
                break;
            case BufferId::kZ:
                each(plane, [&](int, int, u32 b, u32 n, std::size_t o, u32 major) {
                    plane.f[o] =
                        plus ? average_depth(block, b, n) : lowest_depth(block, b, n, major);
                });
                break;
            case BufferId::kN:
                each(plane, [&](int, int, u32 b, u32 n, std::size_t o, u32 major) {
                    if (plus)
                        average_normal(block, b, n, &plane.f[o]);
                    else
                        last_normal(block, b, n, major, &plane.f[o]);
                });
                break;
            case BufferId::kM:
                each(plane, [&](int, int, u32 b, u32 n, std::size_t o, u32 major) {
                    if (plus)
                        average_motion(block, b, n, &plane.f[o]);
                    else
                        last_motion(block, b, n, major, &plane.f[o]);
                });
                break;
            case BufferId::kTag:
                each(plane, [&](int, int, u32 b, u32 n, std::size_t o, u32 major) {
                    u32 r = 0;
                    if (plus)
                        for (u32 i = b; i < b + n; ++i)
                            r = std::max(r, block.tag(i));
                    else
                        r = major != 0 ? major : block.tag(b + n - 1);
                    plane.u[o] = r;
                });
                break;
            case BufferId::kCoverage:
                each(plane, [&](int x, int y, u32, u32, std::size_t o, u32) {
                    plane.f[o] = scratch.majority[region_index(x, y)].coverage;
                });
                break;
            default: {  // user buffers fb0..fb7
                const int ub = user_index(plane.buffer);
                const int comps = plane.components;
                if (plan_.user[ub].content == UserContent::kSamples) {
                    each(plane, [&](int, int, u32, u32 n, std::size_t o, u32) {
                        if (plane.integer) {
                            plane.u[o] = n;
                            return;
                        }
                        for (int c = 0; c < comps; ++c)
                            plane.f[o + c] = c == 0 ? static_cast<float>(n) : 0.0f;
                    });
                } else if (plane.integer) {  // labels: `+` is the maximum, never an average
                    each(plane, [&](int, int, u32 b, u32 n, std::size_t o, u32) {
                        u32 r = 0;
                        if (plus)
                            for (u32 i = b; i < b + n; ++i)
                                r = std::max(r, block.user_u(ub, i));
                        else
                            r = block.user_u(ub, b + n - 1);
                        plane.u[o] = r;
                    });
                } else if (plus) {
                    filter_plane(plane, comps, [&](u32 i) { return block.user(ub, i); });
                } else {
                    each(plane, [&](int, int, u32 b, u32 n, std::size_t o, u32) {
                        const float* v = block.user(ub, b + n - 1);
                        std::copy(v, v + comps, &plane.f[o]);
                    });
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
    auto consider = [&](int sx, int sy) {
        if (!sampled(sx, sy)) return;
        const long d = static_cast<long>(sx - x) * (sx - x) + static_cast<long>(sy - y) * (sy - y);
        if (d < best || (d == best && (sy < ny || (sy == ny && sx < nx)))) {
            best = d;
            nx = sx;
            ny = sy;
        }
    };
    // Square rings of growing radius r, walking only each ring's border (the tie rule above
    // does not depend on the walk's order).
    consider(x, y);
    for (int r = 1; r <= reach; ++r) {
        if (static_cast<long>(r) * r > best) break;  // no pixel of this ring can be closer
        for (int sx = x - r; sx <= x + r; ++sx) {
            consider(sx, y - r);
            consider(sx, y + r);
        }
        for (int sy = y - r + 1; sy <= y + r - 1; ++sy) {
            consider(x - r, sy);
            consider(x + r, sy);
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
