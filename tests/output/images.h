// Small images for the format tests, built from explicit component values.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "framebuffers/typed_image.h"

namespace fbtrace::test {

/// An image of `t` whose pixel (x, y) components are given row by row, bottom row first.
inline fb::TypedImage image_of(fb::DataTypeId t, int w, int h,
                               const std::vector<std::uint32_t>& values) {
    fb::TypedImage im;
    im.allocate(t, w, h);
    std::size_t i = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < im.components(); ++c)
                im.set_uint(x, y, c, values.at(i++));
    EXPECT_EQ(i, values.size());
    return im;
}

}  // namespace fbtrace::test
