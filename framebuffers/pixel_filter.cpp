// PixelFilter: the five pixel filters of the options block as separable weights.
#include "framebuffers/pixel_filter.h"

#include <algorithm>
#include <cmath>

namespace fbtrace::fb {
namespace {

constexpr float kPi = 3.14159265358979323846f;

float sinc(float x) {
    if (std::fabs(x) < 1e-6f) return 1.0f;
    const float px = kPi * x;
    return std::sin(px) / px;
}

// Mitchell–Netravali with B = C = 1/3, on |x| in [0, 2].
float mitchell(float x) {
    constexpr float B = 1.0f / 3.0f, C = 1.0f / 3.0f;
    x = std::fabs(x);
    if (x < 1.0f)
        return ((12 - 9 * B - 6 * C) * x * x * x + (-18 + 12 * B + 6 * C) * x * x + (6 - 2 * B)) /
               6.0f;
    if (x < 2.0f)
        return ((-B - 6 * C) * x * x * x + (6 * B + 30 * C) * x * x + (-12 * B - 48 * C) * x +
                (8 * B + 24 * C)) /
               6.0f;
    return 0.0f;
}

}  // namespace

PixelFilter::PixelFilter(const FilterDesc& desc) : desc_(desc) {
    rx_ = std::max(desc.width, 1e-3f) * 0.5f;
    ry_ = std::max(desc.height, 1e-3f) * 0.5f;
    const float r = std::max(rx_, ry_);
    halo_ = std::max(0, static_cast<int>(std::ceil(r + 0.5f)) - 1);
    pixel_box_ = desc.kind == FilterKind::kBox && desc.width <= 1.0f && desc.height <= 1.0f;
    for (int i = 0; i <= kTable; ++i)
        table_[i] = profile(static_cast<float>(i) / kTable);
}

float PixelFilter::profile(float t) const {
    // t: 0 at the centre, 1 at the support's edge.
    switch (desc_.kind) {
        case FilterKind::kBox:
            return 1.0f;
        case FilterKind::kTriangle:
            return 1.0f - t;
        case FilterKind::kGauss: {
            // sigma = r / 3 (width 3 -> 0.5 pixel), shifted so the weight reaches 0 at the edge.
            const float a = 4.5f;  // 1 / (2 (1/3)^2)
            return std::max(0.0f, std::exp(-a * t * t) - std::exp(-a));
        }
        case FilterKind::kMitchell:
            return mitchell(2.0f * t);
        case FilterKind::kLanczos: {
            const float x = 2.0f * t;  // two lobes across the support
            return sinc(x) * sinc(x / 2.0f);
        }
    }
    return 0.0f;
}

}  // namespace fbtrace::fb
