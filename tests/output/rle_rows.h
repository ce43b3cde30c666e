// Edge-case images for the run-length writers: rows of runs of 1, 2 and 3, runs and literals at
// the formats' limits (127, 128, 129, 255, 256, 257), alternating values, one value, pairs,
// and noise. Each channel takes another row's pattern, so channels differ.
#pragma once

#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include "framebuffers/typed_image.h"

namespace fbtrace::test {

/// Value x of edge-case row pattern `p` (0 … kRlePatterns − 1), 0 to 255.
inline std::uint32_t rle_pattern(int p, int x) {
    const auto noise = [](std::uint32_t v) {
        v ^= v >> 13;
        v *= 0x5bd1e995u;
        return v ^ v >> 15;
    };
    const int limits[] = {127, 128, 129, 255, 256, 257};
    switch (p) {
        case 0:
            return 7;  // one value
        case 1:
            return x % 2 ? 200 : 3;  // alternating
        case 2:
            return static_cast<std::uint32_t>(x / 2);  // pairs
        case 3:
            return noise(static_cast<std::uint32_t>(x)) & 1;  // runs of 1, 2, 3 ...
        case 4:
            return noise(static_cast<std::uint32_t>(x) * 7u + 1) & 255;  // literals
        default: {
            // A run of a limit's length, then a literal of it, and again.
            const int n = limits[(p - 5) % 6];
            const int at = x % (2 * n);
            return at < n ? 90u : static_cast<std::uint32_t>(at & 255);
        }
    }
}

inline constexpr int kRlePatterns = 11;

/// A width × height image of `t` whose row y, channel c, follows pattern (y + 3c) mod
/// kRlePatterns; wider components repeat the byte with a twist in the low byte, floats scale.
inline fb::TypedImage rle_edge_image(fb::DataTypeId t, int width, int height) {
    fb::TypedImage im;
    im.allocate(t, width, height);
    const fb::ComponentType k = im.component();
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < im.components(); ++c) {
                const std::uint32_t v = rle_pattern((y + 3 * c) % kRlePatterns, x);
                if (k == fb::ComponentType::kFloat)
                    im.set_float(x, y, c, static_cast<float>(v) / 255.0f);
                else if (k == fb::ComponentType::kU16)
                    im.set_uint(x, y, c, v << 8 | ((v * 3u) & 255u));
                else
                    im.set_uint(x, y, c, v);
            }
    return im;
}

/// `im` with every 8-bit value cut to four levels: at most 64 colours (bmp's BI_RLE8).
inline fb::TypedImage few_colours(fb::TypedImage im) {
    for (std::uint8_t& v : im.bytes)
        v = static_cast<std::uint8_t>((v & 3) * 85);
    return im;
}

/// The cases: keyword, type, and whether the image is cut to few colours.
struct RleCase {
    std::string_view keyword;
    fb::DataTypeId type;
    int width, height;
    bool few;
};

inline std::vector<RleCase> rle_cases() {
    using T = fb::DataTypeId;
    std::vector<RleCase> cases;
    for (T t : {T::kRgba, T::kRgba16, T::kRgbaFp, T::kRgb, T::kRgb16, T::kRgbFp, T::kRgbe})
        cases.push_back({"rla", t, 1100, 40, false});
    cases.push_back({"rlb", T::kRgba, 1100, 40, false});
    for (T t : {T::kRgba, T::kRgba16, T::kRgb, T::kRgb16})
        cases.push_back({"pic", t, 1100, 40, false});
    cases.push_back({"pic", T::kRgba, 70000 / 2, 3, false});  // runs past 128 and 65535/2
    cases.push_back({"Zpic", T::kZ, 300, 20, false});
    cases.push_back({"alias", T::kRgb, 1100, 40, false});
    for (T t : {T::kRgba, T::kRgba16, T::kRgb, T::kRgb16})
        cases.push_back({"rgb", t, 1100, 40, false});
    for (T t : {T::kRgba, T::kRgb, T::kRgba16})
        cases.push_back({"iff", t, 200, 140, false});
    cases.push_back({"bmp", T::kRgb, 1100, 40, true});
    cases.push_back({"qntpal", T::kRgb, 720, 576, false});
    cases.push_back({"qntntsc", T::kRgb, 720, 486, false});
    return cases;
}

}  // namespace fbtrace::test
