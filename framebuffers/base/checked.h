// Overflow-checked size arithmetic, used before every allocation and file offset (STYLE.md).
#pragma once

#include <cstddef>
#include <optional>

namespace fbtrace {

/// a × b, or nullopt if the product does not fit in std::size_t.
inline std::optional<std::size_t> checked_mul(std::size_t a, std::size_t b) {
    std::size_t r = 0;
    if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
    return r;
}

/// a + b, or nullopt if the sum does not fit in std::size_t.
inline std::optional<std::size_t> checked_add(std::size_t a, std::size_t b) {
    std::size_t r = 0;
    if (__builtin_add_overflow(a, b, &r)) return std::nullopt;
    return r;
}

/// width × height × per_pixel, or nullopt if a dimension is negative or the product overflows.
inline std::optional<std::size_t> checked_image_size(int width, int height, std::size_t per_pixel) {
    if (width < 0 || height < 0) return std::nullopt;
    const auto pixels =
        checked_mul(static_cast<std::size_t>(width), static_cast<std::size_t>(height));
    if (!pixels) return std::nullopt;
    return checked_mul(*pixels, per_pixel);
}

}  // namespace fbtrace
