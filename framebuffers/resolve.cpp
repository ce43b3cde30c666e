// Resolve: mental ray's sample-to-pixel rules (SPEC.md §1) and padding of unsampled pixels.
#include "framebuffers/resolve.h"

#include <algorithm>
#include <bit>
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
                               [label](const auto& seen) { return seen.label == label; });
        if (it == labels.end()) {
            labels.push_back({label, 0, 0.0});
            it = labels.end() - 1;
        }
        ++it->count;
        if (have_z) it->depth_sum += block.z(i);
    }
    Majority best;
    if (labels.empty()) return best;
    const ResolveScratch::LabelCount* winner = &labels[0];
    for (const auto& candidate : labels) {
        if (candidate.count != winner->count) {
            if (candidate.count > winner->count) winner = &candidate;
            continue;
        }
        // Equal counts: compare mean depths exactly (same count, so compare sums).
        if (candidate.depth_sum != winner->depth_sum) {
            if (candidate.depth_sum < winner->depth_sum) winner = &candidate;
        } else if (candidate.label < winner->label) {
            winner = &candidate;
        }
    }
    best.label = winner->label;
    best.coverage = static_cast<float>(winner->count) / static_cast<float>(count);
    return best;
}

// SPEC.md §1 rules over the samples [first, first + count) of one pixel, reading the column
// of buffer `column` and writing the pixel's components to `result`. `major` is the majority
// label when coverage is planned (0: none); the `-` rules are coupled to it, the `+` rules
// ignore it.
void lowest_depth(const SampleBlock& block, BufferId column, std::uint32_t first,
                  std::uint32_t count, std::uint32_t major, float* result) {
    float best = std::numeric_limits<float>::infinity();
    for (std::uint32_t i = first; i < first + count; ++i) {
        const float depth = *block.values(column, i);
        if (depth > 0.0f && (major == 0 || block.tag(i) == major)) best = std::min(best, depth);
    }
    result[0] = best == std::numeric_limits<float>::infinity() ? 0.0f : best;
}

void average_depth(const SampleBlock& block, BufferId column, std::uint32_t first,
                   std::uint32_t count, std::uint32_t, float* result) {
    double sum = 0;
    std::uint32_t hits = 0;
    for (std::uint32_t i = first; i < first + count; ++i) {
        const float depth = *block.values(column, i);
        if (depth > 0.0f) {
            sum += depth;
            ++hits;
        }
    }
    result[0] = hits ? static_cast<float>(sum / hits) : 0.0f;
}

void last_normal(const SampleBlock& block, BufferId column, std::uint32_t first,
                 std::uint32_t count, std::uint32_t major, float* result) {
    result[0] = result[1] = result[2] = 0.0f;
    for (std::uint32_t i = first + count; i-- > first;) {
        const float* normal = block.values(column, i);
        if (!is_null(normal) && (major == 0 || block.tag(i) == major)) {
            std::copy(normal, normal + 3, result);
            return;
        }
    }
}

// The average of the non-null normals, renormalised; a lone normal keeps its bits; if they
// cancel (length below 1e-6 per normal) the last non-null normal (ours).
void average_normal(const SampleBlock& block, BufferId column, std::uint32_t first,
                    std::uint32_t count, std::uint32_t, float* result) {
    double sum[3] = {0, 0, 0};
    std::uint32_t non_null = 0;
    const float* last_any = nullptr;
    for (std::uint32_t i = first; i < first + count; ++i) {
        const float* normal = block.values(column, i);
        if (is_null(normal)) continue;
        for (int c = 0; c < 3; ++c)
            sum[c] += normal[c];
        last_any = normal;
        ++non_null;
    }
    result[0] = result[1] = result[2] = 0.0f;
    if (!last_any) return;
    const double len = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
    if (non_null == 1 || len < 1e-6 * non_null) {
        std::copy(last_any, last_any + 3, result);
        return;
    }
    for (int c = 0; c < 3; ++c)
        result[c] = static_cast<float>(sum[c] / len);
}

void last_motion(const SampleBlock& block, BufferId column, std::uint32_t first,
                 std::uint32_t count, std::uint32_t major, float* result) {
    std::uint32_t pick = first + count - 1;
    if (major != 0)
        for (std::uint32_t i = first; i < first + count; ++i)
            if (block.tag(i) == major) pick = i;
    const float* motion = block.values(column, pick);
    std::copy(motion, motion + 3, result);
}

void average_motion(const SampleBlock& block, BufferId column, std::uint32_t first,
                    std::uint32_t count, std::uint32_t, float* result) {
    double sum[3] = {0, 0, 0};
    std::uint32_t non_null = 0;
    for (std::uint32_t i = first; i < first + count; ++i) {
        const float* motion = block.values(column, i);
        if (is_null(motion)) continue;
        for (int c = 0; c < 3; ++c)
            sum[c] += motion[c];
        ++non_null;
    }
    for (int c = 0; c < 3; ++c)
        result[c] = non_null ? static_cast<float>(sum[c] / non_null) : 0.0f;
}

// One region resolved into one frame buffer set: the pixels, their samples and their
// majority objects, and what filtering needs.
struct RegionPass {
    const PixelGrid& grid;
    const SampleBlock& block;
    const PixelRect& region;
    FrameBufferSet& set;
    int origin_x, origin_y;  // the set's pixel (0, 0) in image pixels
    const PixelFilter& filter;
    ResolveScratch& scratch;
    bool coupled;  // coverage is planned: scratch.majority holds every pixel's majority object
    const Plan& plan;

    std::size_t region_index(int x, int y) const {
        return static_cast<std::size_t>(y - region.y0) * static_cast<std::size_t>(region.width()) +
               static_cast<std::size_t>(x - region.x0);
    }

    // Visits every sampled pixel of the region:
    // visit(x, y, first sample, sample count, plane offset, majority label or 0).
    template <class Visit>
    void each(const Plane& plane, Visit&& visit) const {
        const std::size_t comps = static_cast<std::size_t>(plane.components);
        for (int y = region.y0; y < region.y1; ++y) {
            const std::size_t row = grid.index(region.x0, y);
            const std::uint32_t* count = &grid.count[row];
            const std::uint32_t* begin = &grid.begin[row];
            const ResolveScratch::PixelMajority* major =
                coupled ? &scratch.majority[region_index(region.x0, y)] : nullptr;
            std::size_t offset = plane.index(set.width(), region.x0 - origin_x, y - origin_y);
            for (int x = region.x0, k = 0; x < region.x1; ++x, ++k, offset += comps) {
                if (count[k] == 0) continue;
                visit(x, y, begin[k], count[k], offset, major ? major[k].label : 0u);
            }
        }
    }
};

using u32 = std::uint32_t;

// Adds every sample's weighted components into scratch.filter_sums: per pixel of the region,
// `Comps` weighted sums, the weight sum and the sum of |weight| (see filtered_average).
template <int Comps>
void splat(const RegionPass& pass, BufferId column) {
    constexpr int stride = Comps + 2;
    const PixelFilter& filter = pass.filter;
    const PixelGrid& grid = pass.grid;
    const PixelRect& region = pass.region;
    const int halo = filter.halo();
    const int rw = region.width();
    const PixelRect src{
        std::max(grid.rect.x0, region.x0 - halo), std::max(grid.rect.y0, region.y0 - halo),
        std::min(grid.rect.x1, region.x1 + halo), std::min(grid.rect.y1, region.y1 + halo)};
    std::vector<float>& wx = pass.scratch.filter_wx;
    std::vector<float>& wy = pass.scratch.filter_wy;
    wx.resize(static_cast<std::size_t>(2 * halo + 1));
    wy.resize(static_cast<std::size_t>(2 * halo + 1));
    double* __restrict acc = pass.scratch.filter_sums.data();
    for (int qy = src.y0; qy < src.y1; ++qy) {
        const int py0 = std::max(region.y0, qy - halo), py1 = std::min(region.y1, qy + halo + 1);
        for (int qx = src.x0; qx < src.x1; ++qx) {
            const int px0 = std::max(region.x0, qx - halo);
            const int px1 = std::min(region.x1, qx + halo + 1);
            const std::size_t qi = grid.index(qx, qy);
            const u32 first = grid.begin[qi], end = first + grid.count[qi];
            for (u32 i = first; i < end; ++i) {
                for (int py = py0; py < py1; ++py)
                    wy[static_cast<std::size_t>(py - py0)] =
                        filter.weight_1d_y(pass.block.y(i) - (static_cast<float>(py) + 0.5f));
                for (int px = px0; px < px1; ++px)
                    wx[static_cast<std::size_t>(px - px0)] =
                        filter.weight_1d_x(pass.block.x(i) - (static_cast<float>(px) + 0.5f));
                double sample[Comps];
                const float* values = pass.block.values(column, i);
                for (int c = 0; c < Comps; ++c)
                    sample[c] = values[c];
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
                        for (int c = 0; c < Comps; ++c)
                            row[c] += dw * sample[c];
                        row[Comps] += dw;
                        row[Comps + 1] += std::fabs(dw);
                    }
                }
            }
        }
    }
}

// The filtered average of the plane's buffer column into `plane` for every sampled pixel of
// the region. Each sample is splatted into the pixels whose support holds it, visiting source
// pixels in raster order and their samples in order: every pixel then sums its contributions
// in the same order as a per-pixel gather would, so the result does not depend on how the
// image is cut into tiles. A weight sum near zero (negative lobes cancelling, or no sample
// inside the support) falls back to the pixel's own plain average.
void filtered_average(const RegionPass& pass, Plane& plane) {
    const BufferId column = plane.buffer;
    const int comps = plane.components;
    const int stride = comps + 2;  // components, weight sum, sum of |weight|
    const bool box = pass.filter.is_pixel_box();
    std::vector<double>& acc = pass.scratch.filter_sums;
    if (!box) {
        acc.assign(static_cast<std::size_t>(pass.region.width()) * pass.region.height() *
                       static_cast<std::size_t>(stride),
                   0.0);
        using Splat = void (*)(const RegionPass&, BufferId);
        constexpr std::array<Splat, 4> kSplats = {splat<1>, splat<2>, splat<3>, splat<4>};
        kSplats[static_cast<std::size_t>(std::clamp(comps, 1, 4) - 1)](pass, column);
    }
    pass.each(plane, [&](int x, int y, u32 first, u32 count, std::size_t offset, u32) {
        float* result = &plane.values[offset];
        if (!box) {
            const double* sums = &acc[pass.region_index(x, y) * static_cast<std::size_t>(stride)];
            const double wsum = sums[comps];
            if (wsum > 1e-4 * sums[comps + 1] && wsum > 0.0) {
                for (int c = 0; c < comps; ++c)
                    result[c] = static_cast<float>(sums[c] / wsum);
                return;
            }
        }
        if (count == 1) {  // the sample is the pixel
            const float* values = pass.block.values(column, first);
            std::copy(values, values + comps, result);
            return;
        }
        double sum[4] = {0, 0, 0, 0};
        for (u32 i = first; i < first + count; ++i) {
            const float* values = pass.block.values(column, i);
            for (int c = 0; c < comps; ++c)
                sum[c] += values[c];
        }
        for (int c = 0; c < comps; ++c)
            result[c] = static_cast<float>(sum[c] / count);
    });
}

void last_sample(const RegionPass& pass, Plane& plane) {
    const BufferId column = plane.buffer;
    pass.each(plane, [&](int, int, u32 first, u32 count, std::size_t offset, u32) {
        const u32 last = first + count - 1;
        if (plane.integer) {
            plane.labels[offset] = pass.block.label(column, last);
            return;
        }
        const float* values = pass.block.values(column, last);
        std::copy(values, values + plane.components, &plane.values[offset]);
    });
}

using PixelRule = void (*)(const SampleBlock&, BufferId, u32, u32, u32, float*);

// A per-pixel rule over the plane's own column, for every sampled pixel of the region.
template <PixelRule Rule>
void each_pixel(const RegionPass& pass, Plane& plane) {
    pass.each(plane, [&](int, int, u32 first, u32 count, std::size_t offset, u32 major) {
        Rule(pass.block, plane.buffer, first, count, major, &plane.values[offset]);
    });
}

void label_maximum(const RegionPass& pass, Plane& plane) {
    pass.each(plane, [&](int, int, u32 first, u32 count, std::size_t offset, u32) {
        u32 top = 0;
        for (u32 i = first; i < first + count; ++i)
            top = std::max(top, pass.block.label(plane.buffer, i));
        plane.labels[offset] = top;
    });
}

void label_majority(const RegionPass& pass, Plane& plane) {
    pass.each(plane, [&](int, int, u32 first, u32 count, std::size_t offset, u32 major) {
        plane.labels[offset] =
            major != 0 ? major : pass.block.label(plane.buffer, first + count - 1);
    });
}

void majority_coverage(const RegionPass& pass, Plane& plane) {
    pass.each(plane, [&](int x, int y, u32, u32, std::size_t offset, u32) {
        plane.values[offset] = pass.scratch.majority[pass.region_index(x, y)].coverage;
    });
}

// The `samples` content of a user buffer: the resolve knows the count, the samples do not.
void sample_count(const RegionPass& pass, Plane& plane) {
    pass.each(plane, [&](int, int, u32, u32 count, std::size_t offset, u32) {
        if (plane.integer) {
            plane.labels[offset] = count;
            return;
        }
        for (int c = 0; c < plane.components; ++c)
            plane.values[offset + c] = c == 0 ? static_cast<float>(count) : 0.0f;
    });
}

// Calls visit(sample, weight) for every sample that weighs in pixel (x, y) with the weights,
// order and near-zero fallback of filtered_average; returns the total weight (misses too).
template <class Visit>
double filter_samples(const RegionPass& pass, int x, int y, u32 first, u32 count, Visit&& visit,
                      std::vector<std::pair<u32, double>>& scratch) {
    const PixelFilter& filter = pass.filter;
    const PixelGrid& grid = pass.grid;
    const SampleBlock& block = pass.block;
    double total = 0.0, total_abs = 0.0;
    scratch.clear();
    if (!filter.is_pixel_box()) {
        const int halo = filter.halo();
        const float cx = static_cast<float>(x) + 0.5f, cy = static_cast<float>(y) + 0.5f;
        const int qy0 = std::max(grid.rect.y0, y - halo),
                  qy1 = std::min(grid.rect.y1, y + halo + 1);
        const int qx0 = std::max(grid.rect.x0, x - halo),
                  qx1 = std::min(grid.rect.x1, x + halo + 1);
        for (int qy = qy0; qy < qy1; ++qy)
            for (int qx = qx0; qx < qx1; ++qx) {
                const std::size_t q = grid.index(qx, qy);
                for (u32 i = grid.begin[q], end = i + grid.count[q]; i < end; ++i) {
                    const float wyv = filter.weight_1d_y(block.y(i) - cy);
                    if (wyv == 0.0f) continue;
                    const float w = filter.weight_1d_x(block.x(i) - cx) * wyv;
                    if (w == 0.0f) continue;
                    const double dw = w;
                    total += dw;
                    total_abs += std::fabs(dw);
                    scratch.emplace_back(i, dw);
                }
            }
        if (total > 1e-4 * total_abs && total > 0.0) {
            for (const auto& [i, w] : scratch)
                visit(i, w);
            return total;
        }
    }
    for (u32 i = first; i < first + count; ++i)  // the pixel's own samples, alike
        visit(i, 1.0);
    return count;
}

// Cryptomatte's ranking filter (specification 1.2, "Ranking Pixel Filter"): every sample in the
// pixel filter's support adds its weight to its id; each id's sum over the sum of all weights
// (misses included: they have no id) is its coverage. The weights, their order and the
// fallback are filtered_average's, so a `+` user buffer holding 1 on one object and 0
// elsewhere resolves to exactly that object's coverage. Samples whose names hash alike are one
// id, as the specification wants. Ranks: most coverage first, ties by the id's bits.
void ranked_coverage(const RegionPass& pass, Plane& plane) {
    const bool labels = plane.buffer == BufferId::kCryptoLabel;
    const CryptoNames& names =
        pass.plan.crypto[static_cast<std::size_t>(crypto_layer(plane.buffer))];
    const BufferId column = labels ? BufferId::kTag : plane.buffer;
    const auto layer = static_cast<std::size_t>(crypto_layer(plane.buffer));
    const bool data = pass.plan.crypto_data[layer];
    const int ranks = plane.components / (data ? 2 + kRankData : 2);
    const SampleBlock& block = pass.block;
    std::vector<ResolveScratch::IdWeight>& ids = pass.scratch.ranked;
    auto add = [&](u32 id, double w, u32 sample) {
        auto it = std::find_if(ids.begin(), ids.end(), [id](const auto& e) { return e.id == id; });
        if (it == ids.end()) {
            ids.push_back({id, 0.0, {0, 0, 0, 0, 0, 0, 0}});
            it = ids.end() - 1;
        }
        it->weight += w;
        if (!data) return;
        // The id's depth, normal and motion, weighted as its coverage.
        const float* n = block.n(sample);
        const float* m = block.m(sample);
        const double v[7] = {block.z(sample), n[0], n[1], n[2], m[0], m[1], m[2]};
        for (int k = 0; k < kRankData; ++k)
            it->data[k] += w * v[k];
    };
    auto float_bits = [&](u32 id) -> u32 {
        if (labels) return std::bit_cast<u32>(crypto_id(label_name(id)));
        return id - 1 < names.ids.size() ? std::bit_cast<u32>(names.ids[id - 1]) : 0u;
    };
    std::vector<std::pair<u32, double>> weights;
    pass.each(plane, [&](int x, int y, u32 first, u32 count, std::size_t offset, u32) {
        ids.clear();
        const double total = filter_samples(
            pass, x, y, first, count,
            [&](u32 i, double w) {
                if (const u32 id = block.label(column, i); id != 0) add(id, w, i);
            },
            weights);
        // Sample ids to Cryptomatte ids; names that hash alike become one.
        for (ResolveScratch::IdWeight& e : ids)
            e.id = float_bits(e.id);
        std::sort(ids.begin(), ids.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
        std::size_t kept = 0;
        for (std::size_t i = 0; i < ids.size(); ++i) {
            if (kept > 0 && ids[kept - 1].id == ids[i].id) {
                ids[kept - 1].weight += ids[i].weight;
                for (int k = 0; k < kRankData; ++k)
                    ids[kept - 1].data[k] += ids[i].data[k];
            } else {
                ids[kept++] = ids[i];
            }
        }
        ids.resize(kept);
        std::stable_sort(ids.begin(), ids.end(),
                         [](const auto& a, const auto& b) { return a.weight > b.weight; });
        float* out = &plane.values[offset];
        for (int r = 0; r < ranks; ++r) {
            const bool used = static_cast<std::size_t>(r) < ids.size();
            out[2 * r] = used ? std::bit_cast<float>(ids[static_cast<std::size_t>(r)].id) : 0.0f;
            out[2 * r + 1] =
                used ? static_cast<float>(ids[static_cast<std::size_t>(r)].weight / total) : 0.0f;
            if (!data) continue;
            // After the pairs: rank r's mean depth, unit normal and mean motion (0 if unused).
            float* d = out + 2 * ranks + kRankData * r;
            std::fill(d, d + kRankData, 0.0f);
            if (!used) continue;
            const ResolveScratch::IdWeight& e = ids[static_cast<std::size_t>(r)];
            if (std::fabs(e.weight) < 1e-12) continue;
            d[0] = static_cast<float>(e.data[0] / e.weight);
            const double len =
                std::sqrt(e.data[1] * e.data[1] + e.data[2] * e.data[2] + e.data[3] * e.data[3]);
            for (int k = 0; k < 3; ++k) {
                d[1 + k] = len > 0.0 ? static_cast<float>(e.data[1 + k] / len) : 0.0f;
                d[4 + k] = static_cast<float>(e.data[4 + k] / e.weight);
            }
        }
    });
}

// Deep samples: the pixel's hit samples (with their filter weights) sorted by depth, merged
// per surface: consecutive samples of one instance whose depths differ by at most a tenth of
// the depth. Beyond kDeepSurfaces surfaces the two nearest in depth merge. Surface k's share
// of the pixel, A_k = its weight / the total and C_k = its weighted colour / the total, becomes
// a deep sample of alpha A_k / T_k and colour C_k / T_k, T_k = 1 - (A_0 + ... + A_k-1): the
// front-to-back "over" of the samples then gives C_0 + C_1 + ... = the `+rgba` pixel.
void deep_surfaces(const RegionPass& pass, Plane& plane) {
    const SampleBlock& block = pass.block;
    const CryptoNames& names = pass.plan.crypto[0];
    std::vector<ResolveScratch::DeepHit>& hits = pass.scratch.deep_hits;
    std::vector<ResolveScratch::DeepGroup>& groups = pass.scratch.deep_groups;
    std::vector<std::pair<u32, double>> weights;
    pass.each(plane, [&](int x, int y, u32 first, u32 count, std::size_t offset, u32) {
        hits.clear();
        const double total = filter_samples(
            pass, x, y, first, count,
            [&](u32 i, double w) {
                const float z = block.z(i);
                if (z > 0.0f)
                    hits.push_back(
                        {z, block.label(BufferId::kCryptoObject, i), block.tag(i), w, i});
            },
            weights);
        std::stable_sort(hits.begin(), hits.end(), [](const auto& a, const auto& b) {
            return a.z < b.z || (a.z == b.z && a.id < b.id);
        });
        groups.clear();
        for (const ResolveScratch::DeepHit& h : hits) {
            const float* c = block.rgba(h.sample);
            if (groups.empty() || groups.back().id != h.id ||
                h.z - groups.back().z_back > 0.1f * h.z)
                groups.push_back({h.z, h.z, h.id, h.label, 0.0, 0.0, {0, 0, 0, 0}});
            ResolveScratch::DeepGroup& g = groups.back();
            g.z_back = h.z;
            g.weight += h.weight;
            g.heaviest = g.weight;
            for (int k = 0; k < 4; ++k)
                g.rgba[k] += h.weight * c[k];
        }
        while (groups.size() > static_cast<std::size_t>(kDeepSurfaces)) {
            std::size_t pick = 0;
            for (std::size_t k = 1; k + 1 < groups.size(); ++k)
                if (groups[k + 1].z_front - groups[k].z_back <
                    groups[pick + 1].z_front - groups[pick].z_back)
                    pick = k;
            ResolveScratch::DeepGroup& a = groups[pick];
            const ResolveScratch::DeepGroup& b = groups[pick + 1];
            if (b.heaviest > a.heaviest) {  // the merged sample names its heavier instance
                a.id = b.id;
                a.label = b.label;
                a.heaviest = b.heaviest;
            }
            a.z_back = std::max(a.z_back, b.z_back);
            a.weight += b.weight;
            for (int k = 0; k < 4; ++k)
                a.rgba[k] += b.rgba[k];
            groups.erase(groups.begin() + static_cast<std::ptrdiff_t>(pick) + 1);
        }
        float* out = &plane.values[offset];
        std::fill(out, out + plane.components, 0.0f);
        out[0] = static_cast<float>(groups.size());
        double transmitted = 1.0;
        for (std::size_t k = 0; k < groups.size(); ++k) {
            const ResolveScratch::DeepGroup& g = groups[k];
            float* r = out + 1 + k * kDeepRecord;
            const double alpha = g.rgba[3] / total;
            // A surface behind an opaque front would divide by ~0: keep its share as it is.
            const double t = transmitted > 1e-9 ? transmitted : 1.0;
            for (int c = 0; c < 3; ++c)
                r[c] = static_cast<float>(g.rgba[c] / total / t);
            r[3] = static_cast<float>(alpha / t);
            r[4] = g.z_front;
            r[5] = g.z_back;
            r[6] = g.id - 1 < names.ids.size() ? names.ids[g.id - 1] : 0.0f;
            r[7] = std::bit_cast<float>(g.label);
            transmitted -= alpha;
        }
    });
}

using RuleFn = void (*)(const RegionPass&, Plane&);
struct RuleStep {
    CombineRule rule;
    RuleFn resolve;
};
constexpr std::array<RuleStep, 13> kRuleSteps = {{
    {CombineRule::kFilteredAverage, filtered_average},
    {CombineRule::kLastSample, last_sample},
    {CombineRule::kAverageDepth, each_pixel<average_depth>},
    {CombineRule::kLowestDepth, each_pixel<lowest_depth>},
    {CombineRule::kAverageNormal, each_pixel<average_normal>},
    {CombineRule::kLastNormal, each_pixel<last_normal>},
    {CombineRule::kAverageMotion, each_pixel<average_motion>},
    {CombineRule::kLastMotion, each_pixel<last_motion>},
    {CombineRule::kMaximumLabel, label_maximum},
    {CombineRule::kMajorityLabel, label_majority},
    {CombineRule::kMajorityCoverage, majority_coverage},
    {CombineRule::kRankedCoverage, ranked_coverage},
    {CombineRule::kDeepSurfaces, deep_surfaces},
}};

constexpr bool rule_steps_in_order() {
    for (std::size_t i = 0; i < kRuleSteps.size(); ++i)
        if (static_cast<std::size_t>(kRuleSteps[i].rule) != i) return false;
    return true;
}
static_assert(rule_steps_in_order(), "kRuleSteps must be in CombineRule order");

// Copies one pixel's components between planes of the same layout.
void copy_pixel(const Plane& src, std::size_t from, Plane& dst, std::size_t to) {
    for (int c = 0; c < dst.components; ++c) {
        if (dst.integer)
            dst.labels[to + c] = src.labels[from + c];
        else
            dst.values[to + c] = src.values[from + c];
    }
}

bool zone_sampled(const ResolveScratch& scratch, int x, int y) {
    const PixelRect& zone = scratch.zone_rect;
    return zone.contains(x, y) &&
           scratch.sampled[static_cast<std::size_t>(y - zone.y0) * zone.width() + (x - zone.x0)] !=
               0;
}

struct NearestPixel {
    int x = -1, y = -1;
    bool found() const { return x >= 0; }
};

// The sampled pixel nearest to (x, y) by centre distance; ties: lower row first, then lower
// column. Walks square rings of growing radius, only each ring's border (the tie rule does
// not depend on the walk's order).
NearestPixel nearest_sampled(const ResolveScratch& scratch, int x, int y) {
    NearestPixel nearest;
    long best = std::numeric_limits<long>::max();
    const int reach = std::max(scratch.zone_rect.width(), scratch.zone_rect.height());
    auto consider = [&](int sx, int sy) {
        if (!zone_sampled(scratch, sx, sy)) return;
        const long d = static_cast<long>(sx - x) * (sx - x) + static_cast<long>(sy - y) * (sy - y);
        if (d < best || (d == best && (sy < nearest.y || (sy == nearest.y && sx < nearest.x)))) {
            best = d;
            nearest = {sx, sy};
        }
    };
    consider(x, y);
    for (int radius = 1; radius <= reach; ++radius) {
        if (static_cast<long>(radius) * radius > best) break;  // no pixel of this ring is closer
        for (int sx = x - radius; sx <= x + radius; ++sx) {
            consider(sx, y - radius);
            consider(sx, y + radius);
        }
        for (int sy = y - radius + 1; sy <= y + radius - 1; ++sy) {
            consider(x - radius, sy);
            consider(x + radius, sy);
        }
    }
    return nearest;
}

// The sampled corners of a pixel's lattice cell with their bilinear weights (`+` planes).
struct Corners {
    struct Corner {
        int x, y;
        double weight;
    };
    std::array<Corner, 4> corner{};
    int count = 0;
};

Corners sampled_corners(const ResolveScratch& scratch, int x, int y, const LatticeCell& cell) {
    const double fx = cell.x1 > cell.x0 ? double(x - cell.x0) / (cell.x1 - cell.x0) : 0.0;
    const double fy = cell.y1 > cell.y0 ? double(y - cell.y0) / (cell.y1 - cell.y0) : 0.0;
    const Corners::Corner all[4] = {{cell.x0, cell.y0, (1 - fx) * (1 - fy)},
                                    {cell.x1, cell.y0, fx * (1 - fy)},
                                    {cell.x0, cell.y1, (1 - fx) * fy},
                                    {cell.x1, cell.y1, fx * fy}};
    Corners corners;
    for (const Corners::Corner& c : all)
        if (c.weight > 0.0 && zone_sampled(scratch, c.x, c.y)) corners.corner[corners.count++] = c;
    return corners;
}

// Fills pixel `to` of `dst` from the zone plane `src` by `rule` (not kNearest); `nearest` is
// the nearest sampled pixel's offset in `src`, the fallback of a unit vector that cancels.
void bridge_pixel(const Plane& src, const PixelRect& zone, const Corners& corners, PadRule rule,
                  std::size_t nearest, Plane& dst, std::size_t to) {
    auto at = [&](const Corners::Corner& c) {
        return src.index(zone.width(), c.x - zone.x0, c.y - zone.y0);
    };
    if (rule == PadRule::kMaximum) {
        std::uint32_t top = 0;
        for (int k = 0; k < corners.count; ++k)
            top = std::max(top, src.labels[at(corners.corner[k])]);
        dst.labels[to] = top;
        return;
    }
    // Exclusions as in the per-pixel rules: no-hit depths and null vectors do not count.
    auto excluded = [&](std::size_t i) {
        if (rule == PadRule::kBilinearHits) return src.values[i] <= 0.0f;
        if (rule == PadRule::kBilinearNonNull || rule == PadRule::kBilinearUnit)
            return is_null(&src.values[i]);
        return false;
    };
    double sum[4] = {0, 0, 0, 0};
    double wsum = 0;
    for (int k = 0; k < corners.count; ++k) {
        const std::size_t i = at(corners.corner[k]);
        if (excluded(i)) continue;
        for (int c = 0; c < dst.components; ++c)
            sum[c] += corners.corner[k].weight * src.values[i + c];
        wsum += corners.corner[k].weight;
    }
    if (wsum <= 0.0) {
        for (int c = 0; c < dst.components; ++c)
            dst.values[to + c] = 0.0f;
        return;
    }
    for (int c = 0; c < dst.components; ++c)
        dst.values[to + c] = static_cast<float>(sum[c] / wsum);
    if (rule != PadRule::kBilinearUnit) return;
    const double len = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
    if (len >= 1e-6 * wsum) {
        for (int c = 0; c < 3; ++c)
            dst.values[to + c] = static_cast<float>(sum[c] / len);
    } else {
        copy_pixel(src, nearest, dst, to);  // they cancel (or are not numbers)
    }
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

namespace {

// Sets scratch's zone to `zone` and marks its pixels that hold samples; returns the part of
// the zone the grid covers.
PixelRect mark_sampled(const PixelGrid& grid, const PixelRect& zone, ResolveScratch& scratch) {
    scratch.zone_rect = zone;
    const int zw = zone.width();
    scratch.sampled.assign(static_cast<std::size_t>(zw) * zone.height(), 0);
    const PixelRect inner{std::max(zone.x0, grid.rect.x0), std::max(zone.y0, grid.rect.y0),
                          std::min(zone.x1, grid.rect.x1), std::min(zone.y1, grid.rect.y1)};
    for (int y = inner.y0; y < inner.y1; ++y)
        for (int x = inner.x0; x < inner.x1; ++x)
            if (grid.count[grid.index(x, y)] > 0)
                scratch.sampled[static_cast<std::size_t>(y - zone.y0) * zw + (x - zone.x0)] = 1;
    return inner;
}

}  // namespace

std::vector<PadSource> pad_sources(const PixelGrid& grid, const PixelRect& tile, int pad, int width,
                                   int height) {
    std::vector<PadSource> sources(static_cast<std::size_t>(tile.width()) *
                                   static_cast<std::size_t>(tile.height()));
    if (pad == 0) return sources;
    ResolveScratch scratch;
    mark_sampled(grid, expand(tile, pad, width, height), scratch);
    for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x) {
            const std::size_t p = grid.index(x, y);
            if (grid.count[p] > 0) continue;
            PadSource& source = sources[static_cast<std::size_t>(y - tile.y0) *
                                            static_cast<std::size_t>(tile.width()) +
                                        static_cast<std::size_t>(x - tile.x0)];
            const NearestPixel nearest = nearest_sampled(scratch, x, y);
            source.nearest_x = nearest.x;
            source.nearest_y = nearest.y;
            if (!nearest.found()) continue;
            const Corners corners = sampled_corners(scratch, x, y, grid.cell[p]);
            for (int k = 0; k < corners.count; ++k)
                source.corners[static_cast<std::size_t>(k)] = {
                    corners.corner[k].x, corners.corner[k].y, corners.corner[k].weight};
            source.corner_count = corners.count;
        }
    return sources;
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
    const int zw = zone.width();
    const PixelRect inner = mark_sampled(grid, zone, scratch);
    resolve_region(grid, block, inner, {&scratch.zone, zone.x0, zone.y0}, scratch);
    for (int y = tile.y0; y < tile.y1; ++y) {
        for (int x = tile.x0; x < tile.x1; ++x) {
            if (!zone_sampled(scratch, x, y)) {
                pad_pixel(scratch, x, y, grid.cell[grid.index(x, y)], out);
                continue;
            }
            for (std::size_t p = 0; p < out.planes().size(); ++p) {
                const Plane& src = scratch.zone.planes()[p];
                Plane& dst = out.planes()[p];
                copy_pixel(src, src.index(zw, x - zone.x0, y - zone.y0), dst,
                           dst.index(out.width(), x, y));
            }
        }
    }
}

void Resolver::resolve_region(const PixelGrid& grid, const SampleBlock& block,
                              const PixelRect& region, const Target& target,
                              ResolveScratch& scratch) const {
    const bool coverage = plan_.planned(BufferId::kCoverage);
    const RegionPass pass{grid,    block,   region,   *target.set, target.origin_x, target.origin_y,
                          filter_, scratch, coverage, plan_};
    // The majority object of every pixel, once, for coverage and the coupled `-` buffers.
    if (coverage) {
        scratch.majority.assign(static_cast<std::size_t>(region.width()) * region.height(), {});
        for (int y = region.y0; y < region.y1; ++y)
            for (int x = region.x0; x < region.x1; ++x) {
                const std::size_t pixel = grid.index(x, y);
                if (grid.count[pixel] == 0) continue;
                const Majority major =
                    find_majority(block, grid.begin[pixel], grid.count[pixel], scratch.labels);
                scratch.majority[pass.region_index(x, y)] = {major.label, major.coverage};
            }
    }
    for (Plane& plane : target.set->planes()) {
        if (is_user_buffer(plane.buffer) &&
            plan_.user[user_index(plane.buffer)].content == UserContent::kSamples) {
            sample_count(pass, plane);
            continue;
        }
        const CombineRule rule = combine_rule(plane.buffer, plane.mode, plane.integer);
        kRuleSteps[static_cast<std::size_t>(rule)].resolve(pass, plane);
    }
}

void Resolver::pad_pixel(const ResolveScratch& scratch, int x, int y, const LatticeCell& cell,
                         FrameBufferSet& out) const {
    const NearestPixel nearest = nearest_sampled(scratch, x, y);
    if (!nearest.found()) return;  // nothing sampled nearby: the pixel stays empty
    const PixelRect& zone = scratch.zone_rect;
    const Corners corners = sampled_corners(scratch, x, y, cell);
    for (std::size_t p = 0; p < out.planes().size(); ++p) {
        const Plane& src = scratch.zone.planes()[p];
        Plane& dst = out.planes()[p];
        const std::size_t to = dst.index(out.width(), x, y);
        const std::size_t near = src.index(zone.width(), nearest.x - zone.x0, nearest.y - zone.y0);
        const PadRule rule = pad_rule(dst.buffer, dst.mode, dst.integer);
        if (rule == PadRule::kNearest || corners.count == 0)
            copy_pixel(src, near, dst, to);
        else
            bridge_pixel(src, zone, corners, rule, near, dst, to);
    }
}

}  // namespace fbtrace::fb
