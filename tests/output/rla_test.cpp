// Wavefront RLA (`rla`) and RLB (`rlb`): byte-exact goldens at the run-length edges (8 and
// 16 bits), OpenImageIO and GraphicsMagick reading what we write, and our reader on files from
// other renderers (8, 10, 16 bits and float, cropped windows, field-rendered) against
// OpenImageIO.
#include "output/formats/rla.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "tests/output/oracle.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;
using Bytes = std::vector<std::uint8_t>;
namespace fs = std::filesystem;

void put16(Bytes& b, std::size_t at, int v) {
    b[at] = static_cast<std::uint8_t>(static_cast<unsigned>(v) >> 8);
    b[at + 1] = static_cast<std::uint8_t>(v);
}

/// The 740-byte header we write, field by field (rlb: no revision and no bit counts; without
/// alpha: no matte channel, its type and bits 0).
Bytes header(int w, int h, int bits, bool rlb = false, bool alpha = true) {
    Bytes b(740, 0);
    put16(b, 2, w - 1);           // window right
    put16(b, 6, h - 1);           // window top
    put16(b, 10, w - 1);          // active right
    put16(b, 14, h - 1);          // active top
    put16(b, 16, 1);              // frame
    put16(b, 20, 3);              // colour channels
    put16(b, 22, alpha ? 1 : 0);  // matte channels
    std::memcpy(b.data() + 400, "fbtrace", 7);
    std::memcpy(b.data() + 580, "rgb", 3);
    if (!rlb) {
        put16(b, 26, 0xfffe);
        put16(b, 658, bits);
        put16(b, 662, alpha ? bits : 0);
    }
    return b;
}

/// A whole file from its scanlines (bottom first), each the concatenated channel records.
Bytes file(Bytes head, const std::vector<Bytes>& scanlines) {
    std::size_t at = head.size() + 4 * scanlines.size();
    for (const Bytes& s : scanlines) {
        for (int shift = 24; shift >= 0; shift -= 8)
            head.push_back(static_cast<std::uint8_t>(at >> shift));
        at += s.size();
    }
    for (const Bytes& s : scanlines)
        head.insert(head.end(), s.begin(), s.end());
    return head;
}

/// A channel record: the u16 byte count, then the run-length bytes.
Bytes record(const Bytes& rle) {
    Bytes r;
    r.reserve(rle.size() + 2);  // (without it GCC 12 warns of false bounds in the insert)
    r.push_back(static_cast<std::uint8_t>(rle.size() >> 8));
    r.push_back(static_cast<std::uint8_t>(rle.size()));
    r.insert(r.end(), rle.begin(), rle.end());
    return r;
}

/// test::edge_row(c) coded with signed counts (packets of at most 128).
Bytes edge_row_rle(int c) {
    const auto v = [c](int base) { return static_cast<std::uint8_t>(base + 7 * c); };
    const auto alt = [c](int i) { return static_cast<std::uint8_t>((i % 2 ? 200 : 201) + c); };
    return {0xff, v(10),                                   // 1 value: a literal of one (−1)
            0x01, v(30),                                   // 2: a run (count 1)
            0x7e, v(50),                                   // 127: a run
            0x7f, v(70),                                   // 128: one full run
            0x7f, v(90),  0xff,   v(90),                   // 129: a full run, then a literal of one
            0x7f, v(110), 0x7f,   v(110), 0x2b,   v(110),  // 300: 128 + 128 + 44
            0xfa, alt(0), alt(1), alt(2), alt(3), alt(4), alt(5)};  // alternating: −6
}

TEST(Rla, GoldenRunLengthEdges) {
    const fb::TypedImage im = test::edge_image(T::kRgba);
    Bytes line;
    for (int c = 0; c < 4; ++c) {
        const Bytes r = record(edge_row_rle(c));
        line.insert(line.end(), r.begin(), r.end());
    }
    const Bytes expected = file(header(im.width, 1, 8), {line});
    test::expect_golden("rla", im, expected);
}

TEST(Rla, GoldenOnePixelAndRlb) {
    const fb::TypedImage im = test::image_of(T::kRgba, 1, 1, {1, 2, 3, 4});
    const Bytes line = {0, 2, 0xff, 1, 0, 2, 0xff, 2, 0, 2, 0xff, 3, 0, 2, 0xff, 4};
    test::expect_golden("rla", im, file(header(1, 1, 8), {line}));
    const Bytes rlb = file(header(1, 1, 8, true), {line});
    test::expect_golden("rlb", im, rlb);
    EXPECT_TRUE(find_format("rlb")->sniff(rlb));
    EXPECT_FALSE(find_format("rla")->sniff(rlb));
    EXPECT_FALSE(find_format("rlb")->sniff(test::encode("rla", im)));
}

TEST(Rla, GoldenRgbHasNoMatteChannel) {
    // rgb: three channel records a scanline, matte count, type and bits 0; rgb_16 codes both
    // byte planes of each of the three.
    const fb::TypedImage im = test::image_of(T::kRgb, 1, 1, {1, 2, 3});
    const Bytes line = {0, 2, 0xff, 1, 0, 2, 0xff, 2, 0, 2, 0xff, 3};
    test::expect_golden("rla", im, file(header(1, 1, 8, false, false), {line}));
    const fb::TypedImage wide = test::image_of(T::kRgb16, 1, 1, {0x0102, 0x0304, 0x0506});
    const Bytes wide_line = {0, 4,    0xff, 1, 0xff, 2,    0, 4,    0xff,
                             3, 0xff, 4,    0, 4,    0xff, 5, 0xff, 6};
    test::expect_golden("rla", wide, file(header(1, 1, 16, false, false), {wide_line}));
    for (T t : {T::kRgb, T::kRgb16, T::kRgbFp}) {
        SCOPED_TRACE(std::string(fb::data_type(t).name));
        const fb::TypedImage busy = test::busy_image(t, 70, 9, 5);
        const auto back = test::decode("rla", test::encode("rla", busy), "a.rla");
        ASSERT_TRUE(back);
        EXPECT_EQ(back->type, t);
        EXPECT_EQ(back->bytes, busy.bytes);
    }
}

TEST(Rla, GoldenSixteenBitPlanesAndAlphaRamp) {
    // 2 x 2 rgba_16, bottom scanline first: each channel codes its high byte plane, then its low
    // one. Red's bottom row, 0x1234 0x1235, is a run in the high plane and a literal in the low.
    const fb::TypedImage im =
        test::image_of(T::kRgba16, 2, 2,
                       {0x1234, 0xff00, 7, 0x0000, 0x1235, 0xff00, 7, 0x00ff,    // alpha 0 → 255
                        0xabcd, 0x0001, 7, 0x0100, 0xabcd, 0x0001, 7, 0xffff});  // 256 → 65535
    const auto rec = [](Bytes hi, Bytes lo) {
        hi.insert(hi.end(), lo.begin(), lo.end());
        return record(hi);
    };
    const auto join = [](std::initializer_list<Bytes> rs) {
        Bytes b;
        for (const Bytes& r : rs)
            b.insert(b.end(), r.begin(), r.end());
        return b;
    };
    const Bytes bottom =
        join({rec({0x01, 0x12}, {0xfe, 0x34, 0x35}), rec({0x01, 0xff}, {0x01, 0x00}),
              rec({0x01, 0x00}, {0x01, 0x07}), rec({0x01, 0x00}, {0xfe, 0x00, 0xff})});
    const Bytes top =
        join({rec({0x01, 0xab}, {0x01, 0xcd}), rec({0x01, 0x00}, {0x01, 0x01}),
              rec({0x01, 0x00}, {0x01, 0x07}), rec({0xfe, 0x01, 0xff}, {0xfe, 0x00, 0xff})});
    const Bytes expected = file(header(2, 2, 16), {bottom, top});
    test::expect_golden("rla", im, expected);
}

TEST(Rla, GoldenAlphaRampSplitsLiteralsAt128) {
    fb::TypedImage im = test::filled(T::kRgba, 256, 1, {9, 9, 9, 0});
    for (int x = 0; x < 256; ++x)
        im.set_uint(x, 0, 3, static_cast<std::uint32_t>(x));
    Bytes alpha = {0x80};  // −128: 128 literal bytes
    for (int x = 0; x < 128; ++x)
        alpha.push_back(static_cast<std::uint8_t>(x));
    alpha.push_back(0x80);
    for (int x = 128; x < 256; ++x)
        alpha.push_back(static_cast<std::uint8_t>(x));
    Bytes line;
    for (int c = 0; c < 3; ++c) {
        const Bytes r = record({0x7f, 9, 0x7f, 9});
        line.insert(line.end(), r.begin(), r.end());
    }
    const Bytes a = record(alpha);
    line.insert(line.end(), a.begin(), a.end());
    test::expect_golden("rla", im, file(header(256, 1, 8), {line}));
}

TEST(Rla, OpenImageIoReadsWhatWeWrite) {
    FB_REQUIRE_TOOL("oiiotool");
    FB_REQUIRE_TOOL("pngtopam");
    for (T t : {T::kRgba, T::kRgba16, T::kRgb, T::kRgb16}) {
        const std::string name = std::string("rla-") + std::string(fb::data_type(t).name);
        SCOPED_TRACE(name);
        test::TempDir dir;
        const fb::TypedImage im = test::busy_image(t, 300, 40, 11);
        test::write_bytes(dir / "a.rla", test::encode("rla", im));
        const bool wide = t == T::kRgba16 || t == T::kRgb16;
        const auto rgb = test::oiio_decode(dir / "a.rla", "R,G,B", wide, dir);
        ASSERT_TRUE(rgb);
        EXPECT_TRUE(test::same_pixels(im, *rgb, 0, 3, 0, name + "-oiio"));
        if (im.components() == 3) continue;
        const auto a = test::oiio_decode(dir / "a.rla", "A", wide, dir);
        ASSERT_TRUE(a);
        EXPECT_TRUE(test::same_pixels(im, *a, 3, 1, 0, name + "-oiio-alpha"));
    }
}

// Floating-point RLA (channel type 4, raw little-endian floats; beyond the seed's table):
// OpenImageIO reads back every value, including ones outside 0..1, and so do we.
TEST(Rla, FloatChannelsRoundTripAndOpenImageIoReadsThem) {
    FB_REQUIRE_TOOL("oiiotool");
    const int w = 7, h = 3;
    fb::TypedImage im;
    im.allocate(T::kRgbaFp, w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 4; ++c)
                im.set_float(x, y, c, static_cast<float>(x - 2 * y + c) / 3.0f + 0.001f * c);
    const std::vector<std::uint8_t> bytes = test::encode("rla", im);
    const auto back = test::decode("rla", bytes, "a.rla");
    ASSERT_TRUE(back);
    EXPECT_EQ(back->type, T::kRgbaFp);
    EXPECT_EQ(back->bytes, im.bytes);
    test::TempDir dir;
    test::write_bytes(dir / "a.rla", bytes);
    const test::RunResult r = test::run_decoder("oiiotool --dumpdata " + test::q(dir / "a.rla"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::istringstream lines(r.out);
    std::string line;
    int pixels = 0;
    while (std::getline(lines, line)) {
        int x = 0, row = 0;
        float v[4];
        if (std::sscanf(line.c_str(), " Pixel (%d, %d): %f %f %f %f", &x, &row, &v[0], &v[1], &v[2],
                        &v[3]) != 6)
            continue;
        ++pixels;
        for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(v[c], im.float_at(x, h - 1 - row, c), 1e-8)
                << "pixel " << x << ", row " << row << " from the top, channel " << c;
    }
    EXPECT_EQ(pixels, w * h) << r.out;
}

// GraphicsMagick reads 8-bit RLA, and RLB when told the format (OpenImageIO 2.4.7's oiiotool
// hangs on RLB headers, so it is no oracle for them).
TEST(Rla, GraphicsMagickReadsWhatWeWrite8BitRlaAndRlb) {
    FB_REQUIRE_TOOL("gm");
    FB_REQUIRE_TOOL("pngtopam");
    for (std::string_view keyword : {"rla", "rlb"}) {
        SCOPED_TRACE(std::string(keyword));
        test::TempDir dir;
        const fb::TypedImage im = test::busy_image(T::kRgba, 300, 40, 11);
        test::write_bytes(dir / "a.img", test::encode(keyword, im));
        // GraphicsMagick keeps RLA's colour as stored (no division by alpha) in a PNG.
        ASSERT_EQ(test::run_decoder("gm convert rla:" + test::q(dir / "a.img") + " -depth 8 " +
                                    test::q(dir / "g.png"))
                      .exit_code,
                  0);
        const auto g = test::read_png(dir / "g.png", dir);
        ASSERT_TRUE(g);
        EXPECT_TRUE(test::same_pixels(im, *g, 0, 4, 0, std::string(keyword) + "-gm"));
    }
}

/// Our decoding of a sample, checked against OpenImageIO's; float files compare after both
/// are quantised to 16 bits. `tolerance`: 10-bit values scale to 16 bits by rounding
/// v · 65535 / 1023 here, by bit replication (v << 6 | v >> 4) in OpenImageIO: 1 apart at most.
void expect_like_oiio(const fs::path& rla, T expected_type, int w, int h,
                      std::uint32_t tolerance = 0) {
    SCOPED_TRACE(rla.filename().string());
    const auto im = test::decode("rla", test::read_bytes(rla), rla.string());
    ASSERT_TRUE(im);
    EXPECT_EQ(im->type, expected_type);
    EXPECT_EQ(im->width, w);
    EXPECT_EQ(im->height, h);
    test::TempDir dir;
    const bool fp = im->component() == fb::ComponentType::kFloat;
    const bool wide = fp || im->component() == fb::ComponentType::kU16;
    fb::TypedImage q = *im;
    if (fp) {
        q.allocate(im->components() == 4 ? T::kRgba16 : T::kRgb16, w, h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < im->components(); ++c) {
                    const float v = std::clamp(im->float_at(x, y, c), 0.0f, 1.0f);
                    q.set_uint(x, y, c, static_cast<std::uint32_t>(std::lround(v * 65535.0f)));
                }
    }
    const auto rgb = test::oiio_decode(rla, "R,G,B", wide, dir);
    ASSERT_TRUE(rgb);
    if (fp) tolerance = 1;
    EXPECT_TRUE(test::same_pixels(q, *rgb, 0, 3, tolerance, "sample-" + rla.stem().string()));
    if (im->components() == 4) {
        const auto a = test::oiio_decode(rla, "A", wide, dir);
        ASSERT_TRUE(a);
        EXPECT_TRUE(test::same_pixels(q, *a, 3, 1, tolerance, "sample-a-" + rla.stem().string()));
    }
}

TEST(Rla, ReadsOtherRenderersFilesLikeOpenImageIo) {
    FB_REQUIRE_SAMPLES();
    FB_REQUIRE_TOOL("oiiotool");
    FB_REQUIRE_TOOL("pngtopam");
    const fs::path dir = test::samples_dir() / "oiio-images/rla";
    expect_like_oiio(dir / "ginsu_rgba_nc8.rla", T::kRgba, 512, 512);
    expect_like_oiio(dir / "ginsu_a_nc8.rla", T::kRgba, 512, 512);
    expect_like_oiio(dir / "ginsu_rgb_nc8.rla", T::kRgb, 512, 512);
    expect_like_oiio(dir / "ginsu_rgba_nc10.rla", T::kRgba16, 512, 512, 1);
    expect_like_oiio(dir / "ginsu_rgba_nc16.rla", T::kRgba16, 512, 512);
    expect_like_oiio(dir / "imgmake_rgba_nc8.rla", T::kRgba, 512, 512);
    expect_like_oiio(dir / "imgmake_rgba_nc16.rla", T::kRgba16, 512, 512);
    expect_like_oiio(dir / "ginsu_rgb_ncf.rla", T::kRgbFp, 512, 512);
    // The active window (100 x 100 at x 100, y −100) inside a 512 x 512 window: its pixels only.
    expect_like_oiio(test::samples_dir() / "oiio-testsuite/testsuite/rla/ref/rlacrop.rla", T::kRgb,
                     100, 100);
}

TEST(Rla, TenBitChannelsScaleToSixteenBits) {
    FB_REQUIRE_SAMPLES();
    const fs::path dir = test::samples_dir() / "oiio-images/rla";
    const auto ten = test::decode("rla", test::read_bytes(dir / "ginsu_rgba_nc10.rla"));
    const auto sixteen = test::decode("rla", test::read_bytes(dir / "ginsu_rgba_nc16.rla"));
    ASSERT_TRUE(ten && sixteen);
    // The same render at 10 and 16 bits: v10 · 65535 / 1023 lies within half a 10-bit step.
    std::uint32_t worst = 0;
    for (int y = 0; y < 512; ++y)
        for (int x = 0; x < 512; ++x)
            for (int c = 0; c < 4; ++c) {
                const std::uint32_t a = ten->uint_at(x, y, c), b = sixteen->uint_at(x, y, c);
                worst = std::max(worst, a > b ? a - b : b - a);
            }
    EXPECT_LE(worst, 33u);
}

TEST(Rla, FieldRenderedFilesKeepAllTheirScanlines) {
    FB_REQUIRE_SAMPLES();
    // 8 x 8, one grey channel, every scanline stored (OpenImageIO shows 8 x 4).
    const auto im = test::decode(
        "rla", test::read_bytes(test::samples_dir() /
                                "oiio-testsuite/testsuite/rla/src/field-rendered.rla"));
    ASSERT_TRUE(im);
    EXPECT_EQ(im->type, T::kRgb);
    EXPECT_EQ(im->width, 8);
    EXPECT_EQ(im->height, 8);
    EXPECT_EQ(im->bytes, Bytes(8 * 8 * 3, 0x40));
}

TEST(Rla, RefusesOtherTypesAndSizes) {
    ByteSink a, b, c;
    EXPECT_FALSE(find_format("rla")->write(test::sample_image(T::kZ, 1, 1), {}, a));
    EXPECT_EQ(a.error(),
              "format \"rla\" cannot hold type \"z\" (accepted: rgba, rgba_16, "
              "rgba_fp, rgb, rgb_16, rgb_fp, rgbe)");
    EXPECT_FALSE(find_format("rlb")->write(test::sample_image(T::kRgba16, 1, 1), {}, b));
    EXPECT_EQ(b.error(), "format \"rlb\" cannot hold type \"rgba_16\" (accepted: rgba, rgbe)");
    fb::TypedImage tall;
    tall.allocate(T::kRgba, 1, 32768);
    EXPECT_FALSE(find_format("rla")->write(tall, {}, c));
    EXPECT_EQ(c.error(),
              "cannot write a 1 x 32768 image as \"rla\": RLA and RLB windows hold 1 to "
              "32767 pixels in each direction");
}

}  // namespace
}  // namespace fbtrace::output
