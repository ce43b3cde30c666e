// IEEE 754 binary16 conversion with round-to-nearest-even (subnormals, Inf and NaN kept).
#pragma once

#include <cstdint>

namespace fbtrace::fb {

/// float -> half bits, rounding to nearest even; overflow gives ±Inf, NaN stays NaN.
std::uint16_t float_to_half(float f);
/// half bits -> float (exact).
float half_to_float(std::uint16_t h);

}  // namespace fbtrace::fb
