// Resolve: mental ray's sample-to-pixel rules (SPEC.md §1) — last sample, filtered average,
// lowest and average depth, non-null averages, maximum label, coverage and its coupling,
// and padding of unsampled pixels.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "framebuffers/frame_buffer_set.h"
#include "framebuffers/pixel_filter.h"
#include "framebuffers/sample_block.h"

namespace fbtrace::fb {

/// A rectangle of image pixels [x0, x1) × [y0, y1).
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
    bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
    bool empty() const { return x1 <= x0 || y1 <= y0; }
};

/// Grows `r` by `n` pixels on every side, clipped to [0, w) × [0, h).
PixelRect expand(const PixelRect& r, int n, int w, int h);

/// The corners of the sample-lattice cell an unsampled pixel lies in (image pixels, the
/// corners are sampled pixels); used to bridge `+` buffers.
struct LatticeCell {
    std::int32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// Which samples each pixel of a region holds: the final samples of a pixel are
/// block[begin, begin + count), in the sampler's deterministic order ("last" = the highest).
struct PixelGrid {
    PixelRect rect;
    std::vector<std::uint32_t> begin;
    std::vector<std::uint32_t> count;
    std::vector<LatticeCell> cell;  // meaningful where count == 0; only with_cells

    /// Covers `r` with no samples; `with_cells` when some pixels may stay unsampled.
    void reset(const PixelRect& r, bool with_cells);
    std::size_t index(int x, int y) const {
        return static_cast<std::size_t>(y - rect.y0) * static_cast<std::size_t>(rect.width()) +
               static_cast<std::size_t>(x - rect.x0);
    }
};

/// Per-thread scratch of the resolver, reused between tiles.
struct ResolveScratch {
    FrameBufferSet zone;  // resolved values of the padding zone
    PixelRect zone_rect;
    std::vector<std::uint8_t> sampled;
    struct LabelCount {
        std::uint32_t label;
        std::uint32_t count;
        double depth_sum;
    };
    std::vector<LabelCount> labels;
    struct PixelMajority {
        std::uint32_t label = 0;
        float coverage = 0.0f;
    };
    std::vector<PixelMajority> majority;      // per pixel of the region being resolved
    std::vector<double> filter_sums;          // per pixel: weighted sums, weight sum, |weight| sum
    std::vector<float> filter_wx, filter_wy;  // one sample's weights per column and row
    struct IdWeight {
        std::uint32_t id;  // a sample's id, then the bits of its Cryptomatte float id
        double weight;
        double data[7];  // `rankdata`: weighted sums of depth, normal and motion
    };
    std::vector<IdWeight> ranked;  // one pixel's ids and their summed filter weights
    struct DeepHit {
        float z;
        std::uint32_t id, label;  // the instance's id column (index + 1), its tag
        double weight;
        std::uint32_t sample;  // in the block: its colour
    };
    struct DeepGroup {
        float z_front, z_back;
        std::uint32_t id, label;
        double weight, heaviest;  // summed filter weight; the largest single id's share
        double rgba[4];
    };
    std::vector<DeepHit> deep_hits;      // one pixel's hit samples with their weights
    std::vector<DeepGroup> deep_groups;  // ... merged per surface
};

/// Where an unsampled pixel's values come from (fbview shows it): `-` planes copy the nearest
/// sampled pixel; `+` planes bridge from the sampled corners of its lattice cell, by these
/// weights (before a plane's own exclusions; none: they copy the nearest too).
struct PadSource {
    int nearest_x = -1, nearest_y = -1;  // -1: the pixel is sampled, or nothing is near
    struct Corner {
        int x = 0, y = 0;
        double weight = 0;
    };
    std::array<Corner, 4> corners{};
    int corner_count = 0;
};
/// The pad source of every pixel of `tile` (rendered with padding reach `pad` in a `width` ×
/// `height` image; rows from tile.y0, x fastest), as Resolver::resolve() finds it; sampled
/// pixels get none.
std::vector<PadSource> pad_sources(const PixelGrid& grid, const PixelRect& tile, int pad, int width,
                                   int height);

/// Applies a plan's rules. Stateless apart from the filter table; one per render.
class Resolver {
  public:
    explicit Resolver(const Plan& plan);

    /// Pixels a tile needs beyond its border for filtering: samples are taken there too.
    int filter_halo() const { return filter_.halo(); }

    /// Resolves the pixels of `tile` into `out`. `grid` must cover tile ⊕ (pad + halo) (clipped
    /// to the image) with final samples; `pad` is how far an unsampled pixel of the tile may be
    /// from the sampled pixels it copies or bridges from (0 when every pixel is sampled).
    void resolve(const PixelGrid& grid, const SampleBlock& block, const PixelRect& tile, int pad,
                 FrameBufferSet& out, ResolveScratch& scratch) const;

  private:
    struct Target {
        FrameBufferSet* set;
        int origin_x, origin_y;
    };
    void resolve_region(const PixelGrid& grid, const SampleBlock& block, const PixelRect& region,
                        const Target& target, ResolveScratch& scratch) const;
    void pad_pixel(const ResolveScratch& scratch, int x, int y, const LatticeCell& cell,
                   FrameBufferSet& out) const;

    const Plan& plan_;
    PixelFilter filter_;
};

}  // namespace fbtrace::fb
