// PixelFilter: the five pixel filters of the options block (SPEC.md §4) as separable weights.
#pragma once

#include <array>

#include "framebuffers/plan.h"

namespace fbtrace::fb {

/// Weights of a separable filter centred on a pixel centre. Support: −w/2 ≤ dx < w/2 (half
/// open, so a sample on a shared pixel border is counted once by a box filter).
class PixelFilter {
  public:
    explicit PixelFilter(const FilterDesc& desc);

    /// Weight of a sample at offset (dx, dy) pixels from the pixel centre; may be negative
    /// (mitchell, lanczos lobes).
    float weight(float dx, float dy) const { return lookup(dx, rx_) * lookup(dy, ry_); }
    /// The two factors of weight(): weight(dx, dy) == weight_1d_x(dx) * weight_1d_y(dy).
    float weight_1d_x(float dx) const { return lookup(dx, rx_); }
    float weight_1d_y(float dy) const { return lookup(dy, ry_); }
    /// The exact 1-D profile at t = |d| / radius in [0, 1] (tests of the table).
    float profile(float t) const;
    /// Whole pixels beyond a pixel whose samples can fall inside its support.
    int halo() const { return halo_; }
    /// True for a box no wider than a pixel: the filtered value is the pixel's own average.
    bool is_pixel_box() const { return pixel_box_; }
    const FilterDesc& desc() const { return desc_; }

  private:
    static constexpr int kTable = 4096;
    // The profile tabulated over t in [0, 1] and interpolated linearly (error below 1e-7):
    // filtering evaluates it for every sample of every neighbouring pixel.
    float lookup(float d, float r) const {
        if (d < -r || d >= r) return 0.0f;
        if (desc_.kind == FilterKind::kBox) return 1.0f;
        const float u = (d < 0.0f ? -d : d) / r * kTable;
        const int i = static_cast<int>(u);
        if (i >= kTable) return table_[kTable];
        const float f = u - static_cast<float>(i);
        return table_[i] + f * (table_[i + 1] - table_[i]);
    }

    FilterDesc desc_;
    float rx_, ry_;
    int halo_;
    bool pixel_box_;
    std::array<float, kTable + 1> table_{};
};

}  // namespace fbtrace::fb
