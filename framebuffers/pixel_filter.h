// PixelFilter: the five pixel filters of the options block (SPEC.md §4) as separable weights.
#pragma once

#include "framebuffers/plan.h"

namespace fbtrace::fb {

/// Weights of a separable filter centred on a pixel centre. Support: −w/2 ≤ dx < w/2 (half
/// open, so a sample on a shared pixel border is counted once by a box filter).
class PixelFilter {
  public:
    explicit PixelFilter(const FilterDesc& desc);

    /// Weight of a sample at offset (dx, dy) pixels from the pixel centre; may be negative
    /// (mitchell, lanczos lobes).
    float weight(float dx, float dy) const { return weight_1d(dx, rx_) * weight_1d(dy, ry_); }
    /// Whole pixels beyond a pixel whose samples can fall inside its support.
    int halo() const { return halo_; }
    /// True for a box no wider than a pixel: the filtered value is the pixel's own average.
    bool is_pixel_box() const { return pixel_box_; }
    const FilterDesc& desc() const { return desc_; }

  private:
    float weight_1d(float d, float r) const;

    FilterDesc desc_;
    float rx_, ry_;
    int halo_;
    bool pixel_box_;
};

}  // namespace fbtrace::fb
