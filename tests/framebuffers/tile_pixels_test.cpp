// tile_pixels: what one set packs of some tiles, another set unpacks to the same bits.
#include "framebuffers/tile_pixels.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <vector>

#include "framebuffers/plan.h"

namespace fbtrace::fb {
namespace {

Plan every_kind() {
    Plan plan;
    plan.request(BufferId::kRgba, Interp::kInterpolate, Precision::k8);
    plan.request(BufferId::kZ, Interp::kLast, Precision::kFloat);
    plan.request(BufferId::kZ, Interp::kInterpolate, Precision::kFloat);
    plan.request(BufferId::kTag, Interp::kLast, Precision::kFloat);
    plan.request(BufferId::kN, Interp::kInterpolate, Precision::kFloat);
    return plan;
}

// Every value distinct and some of them awkward: NaN payloads, infinities, -0, subnormals,
// labels up to 2^32 - 1.
void fill(FrameBufferSet& set) {
    std::uint32_t n = 1;
    const float odd[] = {std::numeric_limits<float>::quiet_NaN(),
                         std::numeric_limits<float>::infinity(), -0.0f,
                         std::numeric_limits<float>::denorm_min(), 1e38f};
    for (Plane& p : set.planes()) {
        if (p.integer) {
            for (std::uint32_t& v : p.labels)
                v = n++ * 2654435761u;
        } else {
            for (std::size_t i = 0; i < p.values.size(); ++i)
                p.values[i] = i % 7 == 0 ? odd[i / 7 % 5] : static_cast<float>(n++) * 0.37f;
        }
    }
}

TEST(TilePixels, WhatOneSetPacksAnotherUnpacksBitForBit) {
    const Plan plan = every_kind();
    FrameBufferSet from(plan, 37, 23);
    fill(from);
    FrameBufferSet to(plan, 37, 23);
    const std::vector<PixelRect> tiles = {{0, 0, 16, 16}, {16, 0, 32, 16}, {32, 16, 37, 23},
                                          {0, 16, 16, 23}};
    const std::size_t bytes = packed_tile_bytes(from, tiles);
    std::size_t expected = 0;
    for (const Plane& p : from.planes())
        expected += (16 * 16 * 2 + 5 * 7 + 16 * 7) * static_cast<std::size_t>(p.components) * 4;
    EXPECT_EQ(bytes, expected);
    std::vector<std::uint8_t> packed(bytes);
    pack_tiles(from, tiles, packed.data());
    unpack_tiles(to, tiles, packed.data());
    for (std::size_t k = 0; k < from.planes().size(); ++k) {
        const Plane& a = from.planes()[k];
        const Plane& b = to.planes()[k];
        for (int y = 0; y < 23; ++y)
            for (int x = 0; x < 37; ++x) {
                bool in = false;
                for (const PixelRect& t : tiles)
                    in = in || t.contains(x, y);
                for (int c = 0; c < a.components; ++c) {
                    const std::size_t i = a.index(37, x, y) + static_cast<std::size_t>(c);
                    const std::uint32_t want =
                        !in ? 0u
                            : a.integer ? a.labels[i] : std::bit_cast<std::uint32_t>(a.values[i]);
                    const std::uint32_t got =
                        b.integer ? b.labels[i] : std::bit_cast<std::uint32_t>(b.values[i]);
                    ASSERT_EQ(got, want) << "plane " << k << " pixel " << x << "," << y;
                }
            }
    }
}

}  // namespace
}  // namespace fbtrace::fb
