// Abekas / Quantel frames (`qntpal`, `qntntsc`): golden bytes of Rec.601 colours, the row order
// and the [1 2 1] chroma filter; netpbm's yuvtoppm and FFmpeg's rawvideo uyvy422 reading what we
// write, and our reader on ppmtoyuv's and FFmpeg's frames (mean error at most 2 levels); frames
// of another size refused.
#include "output/formats/quantel.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/output/oracle.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;
using Bytes = std::vector<std::uint8_t>;

/// The 4 bytes of pixel pair `p` (pixels 2p and 2p + 1) of row `row` (from the top).
Bytes pair_at(const Bytes& frame, int row, int p) {
    const std::size_t at = (static_cast<std::size_t>(row) * 360 + static_cast<std::size_t>(p)) * 4;
    return Bytes(frame.begin() + static_cast<std::ptrdiff_t>(at),
                 frame.begin() + static_cast<std::ptrdiff_t>(at + 4));
}

TEST(Quantel, GoldenRec601ColoursRowOrderAndChromaFilter) {
    // Top row white, the rest black; in the bottom row the left half red, the right half blue.
    fb::TypedImage im = test::filled(T::kRgb, 720, 576, {0, 0, 0});
    for (int x = 0; x < 720; ++x) {
        for (int c = 0; c < 3; ++c)
            im.set_uint(x, 575, c, 255);
        im.set_uint(x, 0, x < 360 ? 0 : 2, 255);
    }
    const Bytes frame = test::encode("qntpal", im);
    ASSERT_EQ(frame.size(), 720u * 576u * 2u);
    EXPECT_EQ(pair_at(frame, 0, 0), (Bytes{0x80, 0xeb, 0x80, 0xeb}));  // white: Y 235
    EXPECT_EQ(pair_at(frame, 1, 0), (Bytes{0x80, 0x10, 0x80, 0x10}));  // black: Y 16
    EXPECT_EQ(pair_at(frame, 575, 0), (Bytes{90, 81, 240, 81}));       // red: Cb 90, Y 81, Cr 240
    EXPECT_EQ(pair_at(frame, 575, 179), (Bytes{90, 81, 240, 81}));     // pixels 358, 359: red
    // Pixels 360, 361 blue, 359 red: Cb = (90.2 + 3 · 240) / 4, Cr = (240 + 3 · 109.8) / 4.
    EXPECT_EQ(pair_at(frame, 575, 180), (Bytes{203, 41, 142, 41}));
    EXPECT_EQ(pair_at(frame, 575, 359), (Bytes{240, 41, 110, 41}));  // blue: Cb 240, Y 41, Cr 110
    const auto back = test::decode("qntpal", frame);
    ASSERT_TRUE(back);
    // Back within the quantisation of 8-bit Y'CbCr.
    EXPECT_EQ(back->uint_at(5, 575, 0), 255u);
    EXPECT_EQ(back->uint_at(5, 300, 1), 0u);
    EXPECT_GE(back->uint_at(5, 0, 0), 253u);
    EXPECT_LE(back->uint_at(5, 0, 1), 2u);
    EXPECT_GE(back->uint_at(700, 0, 2), 253u);
}

/// A smooth, colourful frame: what video chroma keeps.
fb::TypedImage gradient(int h) {
    fb::TypedImage im;
    im.allocate(T::kRgb, 720, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < 720; ++x) {
            const std::uint32_t r = static_cast<std::uint32_t>(x * 255 / 719);
            const std::uint32_t g = static_cast<std::uint32_t>(y * 255 / (h - 1));
            im.set_uint(x, y, 0, r);
            im.set_uint(x, y, 1, g);
            im.set_uint(x, y, 2, 255 - (r + g) / 2);
        }
    return im;
}

double mean_error(const fb::TypedImage& a, const fb::TypedImage& b) {
    EXPECT_EQ(a.bytes.size(), b.bytes.size());
    double sum = 0;
    for (std::size_t i = 0; i < a.bytes.size() && i < b.bytes.size(); ++i)
        sum += std::abs(int{a.bytes[i]} - int{b.bytes[i]});
    return sum / static_cast<double>(a.bytes.size());
}

struct Standard {
    const char* keyword;
    int height;
};
constexpr Standard kStandards[] = {{"qntpal", 576}, {"qntntsc", 486}};

TEST(Quantel, NetpbmAndFfmpegReadWhatWeWrite) {
    FB_REQUIRE_TOOL("yuvtoppm");
    FB_REQUIRE_TOOL("ffmpeg");
    for (const Standard& s : kStandards) {
        SCOPED_TRACE(s.keyword);
        test::TempDir dir;
        const fb::TypedImage im = gradient(s.height);
        test::write_bytes(dir / "a.yuv", test::encode(s.keyword, im));
        const std::string size = " 720 " + std::to_string(s.height) + " ";
        ASSERT_EQ(test::run_decoder("yuvtoppm" + size + test::q(dir / "a.yuv") + " > " +
                                    test::q(dir / "n.ppm"))
                      .exit_code,
                  0);
        const auto n = test::read_pnm(dir / "n.ppm");
        ASSERT_TRUE(n);
        EXPECT_LE(mean_error(test::as_image(*n, im), im), 2.0);
        ASSERT_EQ(test::run_decoder("ffmpeg -v error -y -f rawvideo -pix_fmt uyvy422 -s 720x" +
                                    std::to_string(s.height) + " -i " + test::q(dir / "a.yuv") +
                                    " -f image2 -c:v ppm -pix_fmt rgb24 " + test::q(dir / "f.ppm"))
                      .exit_code,
                  0);
        const auto f = test::read_pnm(dir / "f.ppm");
        ASSERT_TRUE(f);
        EXPECT_LE(mean_error(test::as_image(*f, im), im), 2.0);
        // Our reader and netpbm's on the same frame.
        const auto ours = test::decode(s.keyword, test::read_bytes(dir / "a.yuv"));
        ASSERT_TRUE(ours);
        EXPECT_LE(mean_error(*ours, test::as_image(*n, im)), 2.0);
    }
}

TEST(Quantel, ReadsNetpbmAndFfmpegFrames) {
    FB_REQUIRE_TOOL("ppmtoyuv");
    FB_REQUIRE_TOOL("ffmpeg");
    for (const Standard& s : kStandards) {
        SCOPED_TRACE(s.keyword);
        test::TempDir dir;
        const fb::TypedImage im = gradient(s.height);
        test::write_pam(dir / "in.pam", im);
        ASSERT_EQ(test::run_decoder("pamtopnm " + test::q(dir / "in.pam") + " | ppmtoyuv > " +
                                    test::q(dir / "n.yuv"))
                      .exit_code,
                  0);
        const auto n = test::decode(s.keyword, test::read_bytes(dir / "n.yuv"));
        ASSERT_TRUE(n);
        EXPECT_LE(mean_error(*n, im), 2.0);
        ASSERT_EQ(test::run_decoder("ffmpeg -v error -y -i " + test::q(dir / "in.pam") +
                                    " -f rawvideo -pix_fmt uyvy422 " + test::q(dir / "f.yuv"))
                      .exit_code,
                  0);
        const auto f = test::decode(s.keyword, test::read_bytes(dir / "f.yuv"));
        ASSERT_TRUE(f);
        EXPECT_LE(mean_error(*f, im), 2.0);
    }
}

TEST(Quantel, RefusesOtherSizesAndTypes) {
    ByteSink a, b, c;
    EXPECT_FALSE(find_format("qntpal")->write(test::sample_image(T::kRgb, 720, 486), {}, a));
    EXPECT_EQ(a.error(),
              "cannot write a 720 x 486 image as \"qntpal\": a PAL frame is exactly 720 x 576 "
              "pixels (render at resolution 720 576)");
    EXPECT_FALSE(find_format("qntntsc")->write(test::sample_image(T::kRgb, 640, 480), {}, b));
    EXPECT_EQ(b.error(),
              "cannot write a 640 x 480 image as \"qntntsc\": an NTSC frame is exactly 720 x "
              "486 pixels (render at resolution 720 486)");
    EXPECT_FALSE(find_format("qntpal")->write(test::sample_image(T::kRgba, 720, 576), {}, c));
    EXPECT_EQ(c.error(), "format \"qntpal\" cannot hold type \"rgba\" (accepted: rgb)");
}

TEST(Quantel, ReaderKnowsTheTwoFrameSizes) {
    std::string error;
    EXPECT_FALSE(find_format("qntpal")->read(Bytes(1000), "x.yuv", error));
    EXPECT_EQ(error,
              "x.yuv: offset 1000: a Quantel frame has 829440 bytes (PAL, 720 x 576) or "
              "699840 bytes (NTSC, 720 x 486); this file has 1000");
    const auto ntsc = test::decode("qntpal", Bytes(720 * 486 * 2, 0x80));
    ASSERT_TRUE(ntsc);
    EXPECT_EQ(ntsc->height, 486);
}

}  // namespace
}  // namespace fbtrace::output
