// Alias PIX (`alias`): byte-exact goldens at the run edges (1 to 255 a packet, never across a
// scanline), FFmpeg's alias_pix decoder and GraphicsMagick reading what we write, and our reader
// on FFmpeg's alias_pix encoder output.
#include "output/formats/alias_pix.h"

#include <gtest/gtest.h>

#include "tests/output/oracle.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;
using Bytes = std::vector<std::uint8_t>;

Bytes header(int w, int h) {
    Bytes b;
    b.reserve(16);  // (without it GCC 12 warns of false bounds in later inserts)
    b.insert(b.end(),
             {static_cast<std::uint8_t>(w >> 8), static_cast<std::uint8_t>(w),
              static_cast<std::uint8_t>(h >> 8), static_cast<std::uint8_t>(h), 0, 0, 0, 0, 0, 24});
    return b;
}

/// A packet: count, blue, green, red.
void packet(Bytes& b, int count, int r, int g, int bl) {
    b.insert(b.end(), {static_cast<std::uint8_t>(count), static_cast<std::uint8_t>(bl),
                       static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(r)});
}

TEST(AliasPix, GoldenRunEdges) {
    const fb::TypedImage im = test::edge_image(T::kRgb);
    const int w = im.width;
    Bytes expected = header(w, 1);
    const auto px = [&](int count, int base) {
        packet(expected, count, base, base + 7, base + 14);
    };
    px(1, 10);
    px(2, 30);
    px(127, 50);
    px(128, 70);
    px(129, 90);
    px(255, 110);  // 300: the longest packet, then 45
    px(45, 110);
    for (int i = 0; i < 6; ++i) {  // alternating: a packet of one each
        const int v = i % 2 ? 200 : 201;
        packet(expected, 1, v, v + 1, v + 2);
    }
    test::expect_golden("alias", im, expected);
}

TEST(AliasPix, GoldenRunsStopAtScanlinesTopRowFirst) {
    // 256 x 2, every pixel the same: each scanline is 255 + 1, no run crosses into the next.
    Bytes expected = header(256, 2);
    for (int row = 0; row < 2; ++row) {
        packet(expected, 255, 1, 2, 3);
        packet(expected, 1, 1, 2, 3);
    }
    test::expect_golden("alias", test::filled(T::kRgb, 256, 2, {1, 2, 3}), expected);
    // 1 x 2: the top row (y = 1) first.
    Bytes two = header(1, 2);
    packet(two, 1, 4, 5, 6);
    packet(two, 1, 1, 2, 3);
    test::expect_golden("alias", test::image_of(T::kRgb, 1, 2, {1, 2, 3, 4, 5, 6}), two);
}

TEST(AliasPix, ReadsEightBitGrey) {
    const Bytes grey = {0, 3, 0, 1, 0, 0, 0, 0, 0, 8, 2, 50, 1, 90};
    const auto im = test::decode("alias", grey);
    ASSERT_TRUE(im);
    EXPECT_EQ(im->type, T::kRgb);
    EXPECT_EQ(im->bytes, (Bytes{50, 50, 50, 50, 50, 50, 90, 90, 90}));
}

TEST(AliasPix, FfmpegAndGraphicsMagickReadWhatWeWrite) {
    FB_REQUIRE_TOOL("ffmpeg");
    FB_REQUIRE_TOOL("gm");
    FB_REQUIRE_TOOL("pngtopam");
    test::TempDir dir;
    const fb::TypedImage im = test::busy_image(T::kRgb, 300, 40, 9);
    test::write_bytes(dir / "a.pix", test::encode("alias", im));
    ASSERT_EQ(test::run_decoder("ffmpeg -v error -y -f alias_pix -i " + test::q(dir / "a.pix") +
                                " -f image2 -c:v ppm -pix_fmt rgb24 " + test::q(dir / "f.ppm"))
                  .exit_code,
              0);
    const auto f = test::read_pnm(dir / "f.ppm");
    ASSERT_TRUE(f);
    EXPECT_TRUE(test::same_pixels(im, *f, 0, 3, 0, "alias-ffmpeg"));
    ASSERT_EQ(
        test::run_decoder("gm convert pix:" + test::q(dir / "a.pix") + " " + test::q(dir / "g.png"))
            .exit_code,
        0);
    const auto g = test::read_png(dir / "g.png", dir);
    ASSERT_TRUE(g);
    EXPECT_TRUE(test::same_pixels(im, *g, 0, 3, 0, "alias-gm"));
}

TEST(AliasPix, ReadsFfmpegsEncoderOutput) {
    FB_REQUIRE_TOOL("ffmpeg");
    test::TempDir dir;
    const fb::TypedImage im = test::busy_image(T::kRgb, 300, 40, 9);
    test::write_pam(dir / "in.pam", im);
    ASSERT_EQ(
        test::run_decoder("ffmpeg -v error -y -i " + test::q(dir / "in.pam") +
                          " -f image2 -c:v alias_pix -pix_fmt bgr24 " + test::q(dir / "f.pix"))
            .exit_code,
        0);
    const auto back = test::decode("alias", test::read_bytes(dir / "f.pix"));
    ASSERT_TRUE(back);
    EXPECT_EQ(back->bytes, im.bytes);
}

TEST(AliasPix, RefusesOtherTypes) {
    ByteSink a;
    EXPECT_FALSE(find_format("alias")->write(test::sample_image(T::kRgba, 1, 1), {}, a));
    EXPECT_EQ(a.error(), "format \"alias\" cannot hold type \"rgba\" (accepted: rgb)");
}

}  // namespace
}  // namespace fbtrace::output
