// Softimage PICTURE (`pic`) and depth (`Zpic`): byte-exact goldens at the mixed run-length edges,
// OpenImageIO reading our run-length files, our reader on KDE's and Houdini's files (mixed
// run-length and uncompressed packets) against their references, and Zpic's −depth and no-hit
// value with the size taken from the .pic beside it.
#include "output/formats/softimage_pic.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstring>

#include "tests/output/oracle.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;
using Bytes = std::vector<std::uint8_t>;
namespace fs = std::filesystem;

/// The header we write and its two packets: RGB then A, both mixed run-length.
Bytes header(int w, int h) {
    Bytes b;
    b.reserve(112);  // (without it GCC 12 warns of false bounds in the inserts)
    b.insert(b.end(), {0x53, 0x80, 0xf6, 0x34, 0x40, 0x6d, 0x70, 0xa4});  // magic, 3.71f
    b.resize(88, 0);
    b.insert(b.end(), {'P', 'I', 'C', 'T', static_cast<std::uint8_t>(w >> 8),
                       static_cast<std::uint8_t>(w), static_cast<std::uint8_t>(h >> 8),
                       static_cast<std::uint8_t>(h), 0x3f, 0x80, 0, 0, 0, 3, 0, 0});
    b.insert(b.end(), {1, 8, 2, 0xe0, 0, 8, 2, 0x10});
    return b;
}

void append(Bytes& b, const Bytes& more) {
    b.insert(b.end(), more.begin(), more.end());
}

/// test::edge_row() as pixels of `channels` (0, 1, 2 for RGB; 3 for A), mixed run-length.
Bytes edge_row_rle(const std::vector<int>& channels) {
    const auto px = [&](int base) {
        Bytes p;
        for (int c : channels)
            p.push_back(static_cast<std::uint8_t>(base + 7 * c));
        return p;
    };
    const auto alt = [&](int i) {
        Bytes p;
        for (int c : channels)
            p.push_back(static_cast<std::uint8_t>((i % 2 ? 200 : 201) + c));
        return p;
    };
    Bytes b;
    b.push_back(0x00);  // 1 pixel: a literal of one (n + 1)
    append(b, px(10));
    b.push_back(0x81);  // 2: a short run (n − 127)
    append(b, px(30));
    b.push_back(0xfe);  // 127
    append(b, px(50));
    b.push_back(0xff);  // 128: the longest short run
    append(b, px(70));
    append(b, {0x80, 0x00, 0x81});  // 129: 128, then a 16-bit count
    append(b, px(90));
    append(b, {0x80, 0x01, 0x2c});  // 300
    append(b, px(110));
    b.push_back(0x05);  // alternating: a literal of six
    for (int i = 0; i < 6; ++i)
        append(b, alt(i));
    return b;
}

TEST(SoftimagePic, GoldenMixedRunLengthEdges) {
    const fb::TypedImage im = test::edge_image(T::kRgba);
    const int w = im.width;
    Bytes expected = header(w, 1);
    append(expected, edge_row_rle({0, 1, 2}));
    append(expected, edge_row_rle({3}));
    test::expect_golden("pic", im, expected);
}

TEST(SoftimagePic, GoldenScanlinesTopFirstAndAlphaRamp) {
    // 2 x 2: the top row (y = 1) comes first. Then a 256-wide alpha ramp: literals of 128.
    const fb::TypedImage small =
        test::image_of(T::kRgba, 2, 2, {1, 2, 3, 4, 1, 2, 3, 5, 9, 9, 9, 0, 8, 8, 8, 0});
    Bytes expected = header(2, 2);
    append(expected, {0x01, 9, 9, 9, 8, 8, 8, 0x81, 0});  // top: a literal of two, alpha run
    append(expected, {0x81, 1, 2, 3, 0x01, 4, 5});        // bottom
    test::expect_golden("pic", small, expected);

    fb::TypedImage ramp = test::filled(T::kRgba, 256, 1, {6, 7, 8, 0});
    for (int x = 0; x < 256; ++x)
        ramp.set_uint(x, 0, 3, static_cast<std::uint32_t>(x));
    Bytes r = header(256, 1);
    append(r, {0x80, 0x01, 0x00, 6, 7, 8});
    for (int half = 0; half < 2; ++half) {
        r.push_back(0x7f);
        for (int x = 128 * half; x < 128 * (half + 1); ++x)
            r.push_back(static_cast<std::uint8_t>(x));
    }
    test::expect_golden("pic", ramp, r);
}

TEST(SoftimagePic, GoldenOnePixel) {
    Bytes expected = header(1, 1);
    append(expected, {0x00, 10, 20, 30, 0x00, 40});
    test::expect_golden("pic", test::image_of(T::kRgba, 1, 1, {10, 20, 30, 40}), expected);
}

TEST(Zpic, GoldenNegativeDepthAndNoHitTopRowFirst) {
    // Depth 1 and no hit (0) in the bottom row, 2.5 and 100 in the top one.
    const auto bits = [](float f) { return std::bit_cast<std::uint32_t>(f); };
    const fb::TypedImage z =
        test::image_of(T::kZ, 2, 2, {bits(1.0f), bits(0.0f), bits(2.5f), bits(100.0f)});
    const Bytes expected = {0xc0, 0x20, 0, 0, 0xc2, 0xc8, 0,    0,   // −2.5, −100
                            0xbf, 0x80, 0, 0, 0xc7, 0xc3, 0x50, 0};  // −1, −100000
    EXPECT_EQ(test::encode("Zpic", z), expected);
    EXPECT_EQ(kZpicNoHit, -100000.0f);

    // Read back: the size comes from the .pic of the same name.
    test::TempDir dir;
    test::write_bytes(dir / "frame.pic", test::encode("pic", test::sample_image(T::kRgba, 2, 2)));
    const auto back = test::decode("Zpic", expected, (dir / "frame.Zpic").string());
    ASSERT_TRUE(back);
    EXPECT_EQ(back->type, T::kZ);
    EXPECT_EQ(back->bytes, z.bytes);
    EXPECT_EQ(detect_format(expected, (dir / "frame.Zpic").string()), find_format("Zpic"));
}

TEST(Zpic, ReaderNeedsThePictureBesideIt) {
    test::TempDir dir;
    std::string error;
    const Bytes four(16, 0);
    const std::string path = (dir / "lone.Zpic").string();
    EXPECT_FALSE(find_format("Zpic")->read(four, path, error));
    EXPECT_EQ(error, path +
                         ": offset 0: a Zpic has no header: its size comes from the Softimage "
                         "picture of the same name, " +
                         (dir / "lone.pic").string() +
                         ", which cannot be read (No such file or directory)");
    // A picture of another size: the byte count disagrees.
    test::write_bytes(dir / "lone.pic", test::encode("pic", test::sample_image(T::kRgba, 3, 1)));
    EXPECT_FALSE(find_format("Zpic")->read(four, path, error));
    EXPECT_NE(error.find("a Zpic of 3 x 1 pixels"), std::string::npos) << error;
    EXPECT_NE(error.find("has 12 bytes, this file has 16"), std::string::npos) << error;
}

TEST(SoftimagePic, OpenImageIoReadsOurRunLengthFiles) {
    FB_REQUIRE_TOOL("oiiotool");
    FB_REQUIRE_TOOL("pngtopam");
    test::TempDir dir;
    for (T t : {T::kRgba, T::kRgb}) {
        const std::string name = "pic-oiio-" + std::string(fb::data_type(t).name);
        SCOPED_TRACE(name);
        const fb::TypedImage im = test::busy_image(t, 300, 40, 5);
        test::write_bytes(dir / "a.pic", test::encode("pic", im));
        const auto rgb = test::oiio_decode(dir / "a.pic", "R,G,B", false, dir);
        ASSERT_TRUE(rgb);
        EXPECT_TRUE(test::same_pixels(im, *rgb, 0, 3, 0, name));
        if (im.components() == 3) continue;  // (an rgb file has no A channel to ask for)
        const auto a = test::oiio_decode(dir / "a.pic", "A", false, dir);
        ASSERT_TRUE(a);
        EXPECT_TRUE(test::same_pixels(im, *a, 3, 1, 0, name + "-alpha"));
    }
}

// KDE's files: mixed run-length and uncompressed packets, long runs, comments of every length.
TEST(SoftimagePic, ReadsKdeFilesLikeTheirReferencePngs) {
    FB_REQUIRE_SAMPLES();
    FB_REQUIRE_TOOL("pngtopam");
    const fs::path dir = test::samples_dir() / "kimageformats/autotests/pic";
    const std::pair<const char*, const char*> files[] = {
        {"4x4-alpha", "4x4-alpha"},
        {"4x4-alpha-uncompressed", "4x4-alpha"},
        {"4x4-simple-color", "4x4-simple-color"},
        {"4x4-simple-color-uncompressed", "4x4-simple-color"},
        {"long-runs", "long-runs"},
        {"long-comment", "4x4-simple-color"},
        {"short-comment", "4x4-simple-color"},
    };
    for (auto [pic, png] : files) {
        SCOPED_TRACE(pic);
        test::TempDir tmp;
        const fs::path file = dir / (std::string(pic) + ".pic");
        const auto im = test::decode("pic", test::read_bytes(file), file.string());
        ASSERT_TRUE(im);
        const auto ref = test::read_png(dir / (std::string(png) + ".png"), tmp);
        ASSERT_TRUE(ref);
        EXPECT_TRUE(
            test::same_pixels(*im, *ref, 0, im->components(), 0, std::string("kde-") + pic));
    }
}

TEST(SoftimagePic, ReadsHoudiniMixedRunLengthLikeOpenImageIo) {
    FB_REQUIRE_SAMPLES();
    FB_REQUIRE_TOOL("oiiotool");
    FB_REQUIRE_TOOL("pngtopam");
    const fs::path file = test::samples_dir() / "oiio-images/softimage/A4.pic";
    const auto im = test::decode("pic", test::read_bytes(file), file.string());
    ASSERT_TRUE(im);
    EXPECT_EQ(im->type, T::kRgba);
    test::TempDir dir;
    const auto rgb = test::oiio_decode(file, "R,G,B", false, dir);
    ASSERT_TRUE(rgb);
    EXPECT_TRUE(test::same_pixels(*im, *rgb, 0, 3, 0, "a4-oiio"));
    const auto a = test::oiio_decode(file, "A", false, dir);
    ASSERT_TRUE(a);
    EXPECT_TRUE(test::same_pixels(*im, *a, 3, 1, 0, "a4-oiio-alpha"));
}

TEST(SoftimagePic, ReadsAmigaUncompressedPackets) {
    FB_REQUIRE_SAMPLES();
    // 64 x 64 RGB in one uncompressed packet: header, one packet, then 64 · 64 · 3 bytes, the
    // whole file (OpenImageIO 2.4.7 misreads these packets, so it is no reference here).
    const fs::path file = test::samples_dir() / "oiio-images/softimage/astone64.pic";
    const Bytes bytes = test::read_bytes(file);
    EXPECT_EQ(bytes.size(), 104u + 4u + 64u * 64u * 3u);
    const auto im = test::decode("pic", bytes, file.string());
    ASSERT_TRUE(im);
    EXPECT_EQ(im->type, T::kRgb);
    EXPECT_EQ(im->width, 64);
    // The first stored pixel is the top-left one.
    EXPECT_EQ(im->uint_at(0, 63, 0), bytes[108]);
    EXPECT_EQ(im->uint_at(1, 63, 2), bytes[108 + 5]);
    EXPECT_EQ(im->uint_at(63, 0, 2), bytes.back());
}

// A 16-bit R packet and an 8-bit G packet, uncompressed (the file OpenImageIO's fix for mixed
// depths was made with): R stored big-endian, G widened by v · 257, no B, no alpha.
TEST(SoftimagePic, ReadsMixedSixteenAndEightBitPackets) {
    FB_REQUIRE_SAMPLES();
    const fs::path file =
        test::samples_dir() / "oiio-testsuite/testsuite/softimage/src/mixed-bitdepth.pic";
    const auto im = test::decode("pic", test::read_bytes(file), file.string());
    ASSERT_TRUE(im);
    EXPECT_EQ(im->type, T::kRgb16);
    ASSERT_EQ(im->width, 2);
    ASSERT_EQ(im->height, 1);
    const std::uint32_t expected[2][3] = {{0x1122, 0x5555, 0}, {0x3344, 0x6666, 0}};
    for (int x = 0; x < 2; ++x)
        for (int c = 0; c < 3; ++c)
            EXPECT_EQ(im->uint_at(x, 0, c), expected[x][c]) << "x " << x << " c " << c;
}

// rgba_16 (ours beyond the seed's table): 16-bit packets, each value a big-endian u16, runs
// compared on the whole 16-bit value.
TEST(SoftimagePic, GoldenSixteenBitPackets) {
    const fb::TypedImage im = test::image_of(T::kRgba16, 3, 1,
                                             {0x0102, 0x0304, 0x0506, 0xffff, 0x0102, 0x0304,
                                              0x0506, 0xffff, 0x0102, 0x0304, 0x0507, 0x0001});
    Bytes expected = header(3, 1);
    expected[105] = 16;
    expected[109] = 16;
    append(expected, {0x81, 1, 2, 3, 4, 5, 6, 0x00, 1, 2, 3, 4, 5, 7});  // a run of 2, a literal
    append(expected, {0x81, 0xff, 0xff, 0x00, 0x00, 0x01});              // alpha: 2, then 1
    test::expect_golden("pic", im, expected);
    const fb::TypedImage busy = test::sample_image(T::kRgba16, 37, 5, 3);
    const auto back = test::decode("pic", test::encode("pic", busy), "busy.pic");
    ASSERT_TRUE(back);
    EXPECT_EQ(back->bytes, busy.bytes);
}

TEST(SoftimagePic, GoldenRgbHasOneUnchainedPacket) {
    // rgb and rgb_16 write the RGB packet alone (chained 0), as Softimage's own RGB files do.
    const fb::TypedImage im = test::image_of(T::kRgb, 3, 1, {1, 2, 3, 1, 2, 3, 4, 5, 6});
    Bytes expected = header(3, 1);
    expected.resize(expected.size() - 4);
    expected[104] = 0;
    append(expected, {0x81, 1, 2, 3, 0x00, 4, 5, 6});  // a run of 2, a literal of 1
    test::expect_golden("pic", im, expected);
    for (T type : {T::kRgb, T::kRgb16}) {
        const fb::TypedImage busy = test::sample_image(type, 37, 5, 4);
        const auto back = test::decode("pic", test::encode("pic", busy), "busy.pic");
        ASSERT_TRUE(back);
        EXPECT_EQ(back->type, type);
        EXPECT_EQ(back->bytes, busy.bytes);
    }
}

TEST(SoftimagePic, RefusesOtherBitDepths) {
    Bytes b = header(1, 1);
    b[105] = 12;
    append(b, {0x00, 1, 2, 3, 0x00, 4});
    std::string error;
    EXPECT_FALSE(find_format("pic")->read(b, "m.pic", error));
    EXPECT_EQ(error, "m.pic: offset 105: unsupported 12-bit channels (8 or 16)");
}

TEST(SoftimagePic, RefusesOtherTypesAndSizes) {
    ByteSink a, b;
    EXPECT_FALSE(find_format("pic")->write(test::sample_image(T::kZ, 1, 1), {}, a));
    EXPECT_EQ(a.error(),
              "format \"pic\" cannot hold type \"z\" (accepted: rgba, rgba_16, rgb, rgb_16, "
              "rgbe)");
    EXPECT_FALSE(find_format("Zpic")->write(test::sample_image(T::kRgba, 1, 1), {}, b));
    EXPECT_EQ(b.error(), "format \"Zpic\" cannot hold type \"rgba\" (accepted: z)");
}

}  // namespace
}  // namespace fbtrace::output
