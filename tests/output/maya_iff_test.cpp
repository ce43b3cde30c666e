// Maya IFF (`iff`): byte-exact goldens (run-length edges inside a tile, tiles at the image's
// edges, raw tiles where coding does not pay, 16-bit planes), OpenImageIO reading what we write
// (8 and 16 bits, RGB and RGBA), and our reader on third-party 8/16-bit RGB/RGBA files against
// their reference PNGs.
#include "output/formats/maya_iff.h"

#include <gtest/gtest.h>

#include "tests/output/oracle.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;
using Bytes = std::vector<std::uint8_t>;
namespace fs = std::filesystem;

void put32(Bytes& b, std::size_t v) {
    for (int s = 24; s >= 0; s -= 8)
        b.push_back(static_cast<std::uint8_t>(v >> s));
}

void put16(Bytes& b, int v) {
    b.push_back(static_cast<std::uint8_t>(v >> 8));
    b.push_back(static_cast<std::uint8_t>(v));
}

void id(Bytes& b, const char* s) {
    b.insert(b.end(), s, s + 4);
}

struct TileData {
    int x1, y1, x2, y2;
    Bytes data;
};

/// A whole file: FOR4 CIMG, TBHD, FOR4 TBMP, one RGBA chunk per tile, each padded to 4 bytes.
Bytes file(int w, int h, int flags, int bytes, const std::vector<TileData>& tiles) {
    Bytes tbmp;
    tbmp.reserve(1 << 16);
    id(tbmp, "TBMP");
    for (const TileData& t : tiles) {
        id(tbmp, "RGBA");
        put32(tbmp, 8 + t.data.size());
        for (int v : {t.x1, t.y1, t.x2, t.y2})
            put16(tbmp, v);
        tbmp.insert(tbmp.end(), t.data.begin(), t.data.end());
        while (tbmp.size() % 4)
            tbmp.push_back(0);
    }
    Bytes b;
    b.reserve(tbmp.size() + 64);
    id(b, "FOR4");
    put32(b, 4 + 32 + 8 + tbmp.size());
    id(b, "CIMG");
    id(b, "TBHD");
    put32(b, 24);
    put32(b, static_cast<std::size_t>(w));
    put32(b, static_cast<std::size_t>(h));
    put16(b, 1);
    put16(b, 1);
    put32(b, static_cast<std::size_t>(flags));
    put16(b, bytes);
    put16(b, static_cast<int>(tiles.size()));
    put32(b, 1);
    id(b, "FOR4");
    put32(b, tbmp.size());
    b.insert(b.end(), tbmp.begin(), tbmp.end());
    return b;
}

/// One plane of the edge sequence: test::edge_row(c), then 11 pixels of 5 + c.
Bytes edge_plane_rle(int c) {
    const auto v = [c](int base) { return static_cast<std::uint8_t>(base + 7 * c); };
    const auto alt = [c](int i) { return static_cast<std::uint8_t>((i % 2 ? 200 : 201) + c); };
    return {0x00,   v(10),  // 1: a literal of one
            0x81,   v(30),  // 2: a run (high bit)
            0xfe,   v(50),  // 127
            0xff,   v(70),  // 128: the longest run
            0xff,   v(90),
            0x00,   v(90),  // 129: a run and a literal of one
            0xff,   v(110),
            0xff,   v(110),
            0xab,   v(110),  // 300: 128 + 128 + 44
            0x05,   alt(0),
            alt(1), alt(2),
            alt(3), alt(4),
            alt(5),                                     // alternating: six literals
            0x8a,   static_cast<std::uint8_t>(5 + c)};  // 11
}

TEST(MayaIff, GoldenRunLengthEdgesInOneTile) {
    // 64 x 11 = 704 pixels in one tile; each plane lists them bottom row first, runs crossing
    // rows. Planes in reverse order: B, G, R.
    fb::TypedImage im;
    im.allocate(T::kRgb, 64, 11);
    for (int c = 0; c < 3; ++c) {
        std::vector<std::uint32_t> plane = test::edge_row(c);
        plane.resize(704, static_cast<std::uint32_t>(5 + c));
        for (int i = 0; i < 704; ++i)
            im.set_uint(i % 64, i / 64, c, plane[static_cast<std::size_t>(i)]);
    }
    Bytes data;
    for (int c = 2; c >= 0; --c) {
        const Bytes p = edge_plane_rle(c);
        data.insert(data.end(), p.begin(), p.end());
    }
    const Bytes expected = file(64, 11, 1, 0, {{0, 0, 63, 10, data}});
    test::expect_golden("iff", im, expected);
}

TEST(MayaIff, GoldenEdgeTilesAndARawTile) {
    // 65 x 65 of one colour: four tiles, bottom row of tiles first. The 1-pixel corner tile
    // would code to 6 bytes, more than its 3 raw ones: it is stored raw, B, G, R.
    const fb::TypedImage im = test::filled(T::kRgb, 65, 65, {10, 20, 30});
    Bytes big;
    for (int v : {30, 20, 10})
        for (int i = 0; i < 32; ++i)
            big.insert(big.end(), {0xff, static_cast<std::uint8_t>(v)});
    const Bytes strip = {0xbf, 30, 0xbf, 20, 0xbf, 10};  // 64 pixels a plane
    const Bytes expected = file(65, 65, 1, 0,
                                {{0, 0, 63, 63, big},
                                 {64, 0, 64, 63, strip},
                                 {0, 64, 63, 64, strip},
                                 {64, 64, 64, 64, {30, 20, 10}}});
    test::expect_golden("iff", im, expected);
}

TEST(MayaIff, GoldenSixteenBitPlanesHighBytesFirst) {
    // rgb_16, 8 x 1 of one colour: planes B hi, G hi, R hi, B lo, G lo, R lo, runs of 8.
    const fb::TypedImage im = test::filled(T::kRgb16, 8, 1, {0x1234, 0x5678, 0x9abc});
    const Bytes data = {0x87, 0x9a, 0x87, 0x56, 0x87, 0x12, 0x87, 0xbc, 0x87, 0x78, 0x87, 0x34};
    const Bytes expected = file(8, 1, 1, 1, {{0, 0, 7, 0, data}});
    test::expect_golden("iff", im, expected);
}

TEST(MayaIff, GoldenSixteenBitRawTileAndAlpha) {
    // rgba_16, 2 x 1 whose low bytes differ: 8 planes of 2 pixels code to 19 bytes, more than
    // the 16 raw ones: raw, each pixel A, B, G, R, high byte first. Alpha ramps 0 → 0xffff.
    const fb::TypedImage im = test::image_of(
        T::kRgba16, 2, 1, {0x0102, 0x0304, 0x0506, 0x0000, 0x0103, 0x0304, 0x0506, 0xffff});
    const Bytes data = {0x00, 0x00, 0x05, 0x06, 0x03, 0x04, 0x01, 0x02,
                        0xff, 0xff, 0x05, 0x06, 0x03, 0x04, 0x01, 0x03};
    const Bytes expected = file(2, 1, 3, 1, {{0, 0, 1, 0, data}});
    test::expect_golden("iff", im, expected);
}

TEST(MayaIff, GoldenOnePixelRgba) {
    // Raw (4 bytes beat a 8-byte coding): A, B, G, R.
    test::expect_golden("iff", test::image_of(T::kRgba, 1, 1, {1, 2, 3, 4}),
                        file(1, 1, 3, 0, {{0, 0, 0, 0, {4, 3, 2, 1}}}));
}

// OpenImageIO's reader, every type (its 16-bit RGBA writer is wrong, its reader is not: it reads
// the third-party 16-bit RGBA file below like its reference PNG).
TEST(MayaIff, OpenImageIoReadsWhatWeWrite) {
    FB_REQUIRE_TOOL("oiiotool");
    FB_REQUIRE_TOOL("pngtopam");
    for (T t : {T::kRgb, T::kRgba, T::kRgb16, T::kRgba16}) {
        const std::string name = std::string("iff-") + std::string(fb::data_type(t).name);
        SCOPED_TRACE(name);
        test::TempDir dir;
        const fb::TypedImage im = test::busy_image(t, 150, 70, 13);
        test::write_bytes(dir / "a.iff", test::encode("iff", im));
        const bool wide = t == T::kRgb16 || t == T::kRgba16;
        const auto rgb = test::oiio_decode(dir / "a.iff", "R,G,B", wide, dir);
        ASSERT_TRUE(rgb);
        EXPECT_TRUE(test::same_pixels(im, *rgb, 0, 3, 0, name + "-oiio"));
        if (im.components() == 4) {
            const auto a = test::oiio_decode(dir / "a.iff", "A", wide, dir);
            ASSERT_TRUE(a);
            EXPECT_TRUE(test::same_pixels(im, *a, 3, 1, 0, name + "-oiio-alpha"));
        }
    }
}

TEST(MayaIff, ReadsThirdPartyFilesLikeTheirReferencePngs) {
    FB_REQUIRE_SAMPLES();
    FB_REQUIRE_TOOL("pngtopam");
    const fs::path dir = test::samples_dir() / "kimageformats/autotests/read/iff";
    const std::pair<const char*, T> files[] = {{"ps_testcard_rgb_maya", T::kRgb},
                                               {"ps_testcard_rgba_maya", T::kRgba},
                                               {"ps_testcard_rgb16_maya", T::kRgb16},
                                               {"ps_testcard_rgba16_maya", T::kRgba16}};
    for (auto [stem, type] : files) {
        SCOPED_TRACE(stem);
        test::TempDir tmp;
        const fs::path iff = dir / (std::string(stem) + ".iff");
        const auto im = test::decode("iff", test::read_bytes(iff), iff.string());
        ASSERT_TRUE(im);
        EXPECT_EQ(im->type, type);
        const auto ref = test::read_png(dir / (std::string(stem) + ".png"), tmp);
        ASSERT_TRUE(ref);
        EXPECT_TRUE(
            test::same_pixels(*im, *ref, 0, im->components(), 0, std::string("kde-") + stem));
    }
}

TEST(MayaIff, ReadsARawSixteenBitTileBesideADepthBuffer) {
    FB_REQUIRE_SAMPLES();
    FB_REQUIRE_TOOL("oiiotool");
    FB_REQUIRE_TOOL("pngtopam");
    // 1 x 1 RGBA 16-bit, uncompressed, with a ZBUF chunk (skipped).
    const fs::path iff = test::samples_dir() / "oiio-testsuite/testsuite/iff/src/tiny_rgba16z.iff";
    const auto im = test::decode("iff", test::read_bytes(iff), iff.string());
    ASSERT_TRUE(im);
    EXPECT_EQ(im->type, T::kRgba16);
    test::TempDir dir;
    const auto rgb = test::oiio_decode(iff, "R,G,B", true, dir);
    ASSERT_TRUE(rgb);
    EXPECT_TRUE(test::same_pixels(*im, *rgb, 0, 3, 0, "tiny-oiio"));
}

TEST(MayaIff, RefusesOtherTypes) {
    ByteSink a;
    EXPECT_FALSE(find_format("iff")->write(test::sample_image(T::kRgbaFp, 1, 1), {}, a));
    EXPECT_EQ(a.error(),
              "format \"iff\" cannot hold type \"rgba_fp\" (accepted: rgb, rgba, rgb_16, rgba_16)");
}

}  // namespace
}  // namespace fbtrace::output
