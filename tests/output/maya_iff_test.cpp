// Maya IFF (`iff`): byte-exact goldens (run-length edges inside a tile, tiles at the image's
// edges, raw tiles where coding does not pay, 16-bit planes, ZBUF depth beside the colour),
// OpenImageIO reading what we write (8 and 16 bits, RGB and RGBA, the colour of a file with
// depth), and our reader on third-party 8/16-bit RGB/RGBA files against their reference PNGs
// and on a third-party file's depth.
#include "output/formats/maya_iff.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>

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
    for (int i = 0; i < 4; ++i)
        b.push_back(static_cast<std::uint8_t>(s[i]));
}

struct TileData {
    int x1, y1, x2, y2;
    Bytes data;
};

/// A whole file: FOR4 CIMG, TBHD, FOR4 TBMP, one RGBA chunk per tile, then a ZBUF chunk per
/// tile if `depths` has them (or each after its RGBA chunk, `interleaved`), each chunk padded
/// to 4 bytes.
Bytes file(int w, int h, int flags, int bytes, const std::vector<TileData>& tiles,
           const std::vector<TileData>& depths = {}, bool interleaved = false) {
    Bytes tbmp;
    tbmp.reserve(1 << 16);
    id(tbmp, "TBMP");
    const auto chunk = [&](const char* tag, const TileData& t) {
        id(tbmp, tag);
        put32(tbmp, 8 + t.data.size());
        for (int v : {t.x1, t.y1, t.x2, t.y2})
            put16(tbmp, v);
        tbmp.insert(tbmp.end(), t.data.begin(), t.data.end());
        while (tbmp.size() % 4)
            tbmp.push_back(0);
    };
    for (std::size_t i = 0; i < tiles.size(); ++i) {
        chunk("RGBA", tiles[i]);
        if (interleaved && i < depths.size()) chunk("ZBUF", depths[i]);
    }
    for (const TileData& t : depths)
        if (!interleaved) chunk("ZBUF", t);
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
    // 1 x 1 RGBA 16-bit, uncompressed, with a ZBUF chunk (read_layers reads it, below).
    const fs::path iff = test::samples_dir() / "oiio-testsuite/testsuite/iff/src/tiny_rgba16z.iff";
    const auto im = test::decode("iff", test::read_bytes(iff), iff.string());
    ASSERT_TRUE(im);
    EXPECT_EQ(im->type, T::kRgba16);
    test::TempDir dir;
    const auto rgb = test::oiio_decode(iff, "R,G,B", true, dir);
    ASSERT_TRUE(rgb);
    EXPECT_TRUE(test::same_pixels(*im, *rgb, 0, 3, 0, "tiny-oiio"));
}

/// An image of type z from depths given bottom row first.
fb::TypedImage depth_image(int w, int h, const std::vector<float>& depths) {
    fb::TypedImage im;
    im.allocate(T::kZ, w, h);
    for (int i = 0; i < w * h; ++i)
        im.set_float(i % w, i / w, 0, depths[static_cast<std::size_t>(i)]);
    return im;
}

/// "+rgba,z" as the executor hands it to the format.
std::vector<std::uint8_t> encode_with_depth(const fb::TypedImage& colour,
                                            const fb::TypedImage& depth) {
    const Layer layers[2] = {
        {fb::BufferId::kRgba, fb::Interp::kInterpolate, fb::UserContent::kMaterial, &colour},
        {fb::BufferId::kZ, fb::Interp::kLast, fb::UserContent::kMaterial, &depth}};
    ByteSink sink;
    EXPECT_TRUE(find_format("iff")->write_layers(std::span<const Layer>(layers), {}, sink))
        << sink.error();
    return sink.bytes();
}

/// A float's four bytes, most significant first (ZBUF's byte order).
Bytes be_float(float v) {
    Bytes b;
    put32(b, std::bit_cast<std::uint32_t>(v));
    return b;
}

// 3 x 2 with depths 2, no hit, 4 / 0.5, 1, 8: ZBUF stores 1/depth (-1/z of the eye-space z),
// 0 for no hit: 3f000000 00000000 3e800000 / 40000000 3f800000 3e000000, bottom row first, as
// four byte planes, most significant first. Flags 7: RGB, alpha, Z.
TEST(MayaIff, GoldenDepthPlanesBesideTheColour) {
    const fb::TypedImage colour = test::filled(T::kRgba, 3, 2, {9, 8, 7, 255});
    const fb::TypedImage depth = depth_image(3, 2, {2, 0, 4, 0.5f, 1, 8});
    const Bytes z = {0x05, 0x3f, 0x00, 0x3e, 0x40, 0x3f, 0x3e,  // literal of six
                     0x81, 0x00, 0x03, 0x80, 0x00, 0x80, 0x00,  // a run of two, four literals
                     0x85, 0x00, 0x85, 0x00};                   // runs of six
    const Bytes rgba = {0x85, 255, 0x85, 7, 0x85, 8, 0x85, 9};  // planes A, B, G, R: runs of 6
    const Bytes expected = file(3, 2, 7, 0, {{0, 0, 2, 1, rgba}}, {{0, 0, 2, 1, z}});
    EXPECT_EQ(encode_with_depth(colour, depth), expected);
    std::string error;
    const auto layers = find_format("iff")->read_layers(expected, "mem", error);
    ASSERT_TRUE(layers) << error;
    ASSERT_EQ(layers->size(), 2u);
    EXPECT_EQ((*layers)[0].label, "RGBA");
    EXPECT_EQ((*layers)[0].image.bytes, colour.bytes);
    EXPECT_EQ((*layers)[1].label, "Z");
    EXPECT_EQ((*layers)[1].channels, std::vector<std::string>{"Z"});
    EXPECT_EQ((*layers)[1].image.type, T::kZ);
    EXPECT_EQ((*layers)[1].image.bytes, depth.bytes);  // these reciprocals are exact
    // The colour alone, as read() and every single-image tool sees the file.
    EXPECT_EQ(test::decode("iff", expected)->bytes, colour.bytes);
}

// One pixel: four planes of one byte would code to 8 bytes, more than the 4 raw ones: the
// float raw, big-endian.
TEST(MayaIff, GoldenOnePixelRawDepth) {
    const fb::TypedImage colour = test::image_of(T::kRgb, 1, 1, {1, 2, 3});
    EXPECT_EQ(encode_with_depth(colour, depth_image(1, 1, {0.5f})),
              file(1, 1, 5, 0, {{0, 0, 0, 0, {3, 2, 1}}}, {{0, 0, 0, 0, be_float(2.0f)}}));
}

// 64 x 1 of one depth: each of the four byte planes (most significant first) is one run.
TEST(MayaIff, GoldenRunLengthDepthPlanesMostSignificantFirst) {
    const fb::TypedImage colour = test::filled(T::kRgb, 64, 1, {1, 2, 3});
    const fb::TypedImage depth = depth_image(64, 1, std::vector<float>(64, 3.0f));
    const Bytes f = be_float(1.0f / 3.0f);  // 3e aa aa ab
    const Bytes z = {0xbf, f[0], 0xbf, f[1], 0xbf, f[2], 0xbf, f[3]};
    const Bytes rgb = {0xbf, 3, 0xbf, 2, 0xbf, 1};
    EXPECT_EQ(encode_with_depth(colour, depth),
              file(64, 1, 5, 0, {{0, 0, 63, 0, rgb}}, {{0, 0, 63, 0, z}}));
}

// Several tiles, noise and runs, 0 (no hit), huge and tiny depths: the colour comes back as
// written, each depth as the reciprocal of its reciprocal (within two float steps).
TEST(MayaIff, DepthRoundTripsThroughOurReader) {
    for (T t : {T::kRgba, T::kRgb16, T::kRgbe}) {
        SCOPED_TRACE(std::string(fb::data_type(t).name));
        const int w = 150, h = 70;
        const fb::TypedImage colour = test::busy_image(t, w, h, 5);
        std::vector<float> d(static_cast<std::size_t>(w * h));
        for (std::size_t i = 0; i < d.size(); ++i)
            d[i] = i % 7 == 0 ? 0.0f : i % 5 == 0 ? 2.5f : 0.001f * static_cast<float>(i) + 1e-3f;
        d[1] = 1e30f;
        d[2] = 1e-30f;
        const fb::TypedImage depth = depth_image(w, h, d);
        const Bytes bytes = encode_with_depth(colour, depth);
        std::string error;
        const auto layers = find_format("iff")->read_layers(bytes, "mem", error);
        ASSERT_TRUE(layers) << error;
        ASSERT_EQ(layers->size(), 2u);
        const fb::TypedImage& back = (*layers)[1].image;
        EXPECT_EQ((*layers)[0].image.bytes, colour.bytes);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const float want = depth.float_at(x, y, 0);
                const float got = back.float_at(x, y, 0);
                if (want == 0.0f)
                    ASSERT_EQ(got, 0.0f) << x << " " << y;
                else
                    ASSERT_NEAR(got, want, want * 2.5e-7f) << x << " " << y;
            }
    }
}

// OpenImageIO 2.4 reads Maya IFF's RGBA tiles and no ZBUF chunks (its reader has no depth
// channel for files with colour): the colour of a "+rgba,z" file of six tiles reads as written
// (its ZBUF chunks come after the RGBA ones, where it never looks; see maya_iff.cpp).
TEST(MayaIff, OpenImageIoReadsTheColourBesideADepth) {
    FB_REQUIRE_TOOL("oiiotool");
    FB_REQUIRE_TOOL("pngtopam");
    test::TempDir dir;
    const fb::TypedImage colour = test::busy_image(T::kRgba, 150, 70, 3);
    std::vector<float> d(150 * 70);
    for (std::size_t i = 0; i < d.size(); ++i)
        d[i] = i % 3 == 0 ? 0.0f : 1.0f + static_cast<float>(i % 41);
    test::write_bytes(dir / "a.iff", encode_with_depth(colour, depth_image(150, 70, d)));
    const test::RunResult info = test::run_decoder("oiiotool --info -v " + test::q(dir / "a.iff"));
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_NE(info.out.find("150 x   70, 4 channel"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("channel list: R, G, B, A"), std::string::npos) << info.out;
    const auto rgb = test::oiio_decode(dir / "a.iff", "R,G,B", false, dir);
    ASSERT_TRUE(rgb);
    EXPECT_TRUE(test::same_pixels(colour, *rgb, 0, 3, 0, "iff-depth-oiio"));
    const auto a = test::oiio_decode(dir / "a.iff", "A", false, dir);
    ASSERT_TRUE(a);
    EXPECT_TRUE(test::same_pixels(colour, *a, 3, 1, 0, "iff-depth-oiio-alpha"));
}

// A third-party writer's depth (OpenImageIO's test file: one pixel, ZBUF value 1.5).
TEST(MayaIff, ReadsTheDepthOfAThirdPartyFile) {
    FB_REQUIRE_SAMPLES();
    const fs::path iff = test::samples_dir() / "oiio-testsuite/testsuite/iff/src/tiny_rgba16z.iff";
    std::string error;
    const auto layers = find_format("iff")->read_layers(test::read_bytes(iff), iff.string(), error);
    ASSERT_TRUE(layers) << error;
    ASSERT_EQ(layers->size(), 2u);
    EXPECT_EQ((*layers)[0].image.type, T::kRgba16);
    EXPECT_FLOAT_EQ((*layers)[1].image.float_at(0, 0, 0), 1.0f / 1.5f);
}

// Readers find a tile's chunks by their coordinates: ZBUF chunks between the RGBA ones read too.
TEST(MayaIff, ReadsDepthChunksInAnyOrder) {
    const Bytes bytes = file(2, 1, 7, 0, {{0, 0, 0, 0, {4, 3, 2, 1}}, {1, 0, 1, 0, {8, 7, 6, 5}}},
                             {{0, 0, 0, 0, be_float(0.5f)}, {1, 0, 1, 0, be_float(0.25f)}}, true);
    std::string error;
    const auto layers = find_format("iff")->read_layers(bytes, "m", error);
    ASSERT_TRUE(layers) << error;
    ASSERT_EQ(layers->size(), 2u);
    EXPECT_EQ((*layers)[0].image.bytes,
              test::image_of(T::kRgba, 2, 1, {1, 2, 3, 4, 5, 6, 7, 8}).bytes);
    EXPECT_EQ((*layers)[1].image.float_at(0, 0, 0), 2.0f);
    EXPECT_EQ((*layers)[1].image.float_at(1, 0, 0), 4.0f);
}

TEST(MayaIff, RefusesDepthChunksThatDoNotMatchTheHeader) {
    const Bytes rgba = {4, 3, 2, 1};
    std::string error;
    // Flag 4 without ZBUF chunks.
    EXPECT_FALSE(
        find_format("iff")->read_layers(file(1, 1, 7, 0, {{0, 0, 0, 0, rgba}}), "m", error));
    EXPECT_EQ(error,
              "m: offset 76: the header announces 1 tiles with depth (flag 4), the file holds 0 "
              "ZBUF chunks");
    // A ZBUF chunk shorter than its raw float is run-length data: a run of 64 passes its pixel.
    EXPECT_FALSE(find_format("iff")->read_layers(
        file(1, 1, 7, 0, {{0, 0, 0, 0, rgba}}, {{0, 0, 0, 0, {0x3f, 0x80}}}), "m", error));
    EXPECT_EQ(error,
              "m: offset 92: depth tile 0 plane 0: a packet of 64 bytes at pixel 0 passes the "
              "tile's 1");
    // Without flag 4, ZBUF chunks are not the image's: skipped.
    const auto layers = find_format("iff")->read_layers(
        file(1, 1, 3, 0, {{0, 0, 0, 0, rgba}}, {{0, 0, 0, 0, be_float(1.0f)}}), "m", error);
    ASSERT_TRUE(layers) << error;
    EXPECT_EQ(layers->size(), 1u);
}

TEST(MayaIff, RefusesOtherTypes) {
    ByteSink a;
    EXPECT_FALSE(find_format("iff")->write(test::sample_image(T::kRgbaFp, 1, 1), {}, a));
    EXPECT_EQ(a.error(),
              "format \"iff\" cannot hold type \"rgba_fp\" (accepted: rgb, rgba, rgb_16, rgba_16, "
              "rgbe)");
}

}  // namespace
}  // namespace fbtrace::output
