// Byte-exact goldens of the hand-written tga, bmp and map writers; map's other byte order,
// pyramid and memory-mapped reading.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>

#include "output/formats/bmp.h"
#include "output/formats/map_image.h"
#include "output/formats/tga.h"
#include "tests/output/images.h"
#include "tests/support/test_support.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;
using Bytes = std::vector<std::uint8_t>;

using test::image_of;

Bytes written(const FormatDesc& f, const fb::TypedImage& im, WriteOptions o = {}) {
    ByteSink sink;
    EXPECT_TRUE(f.write(im, o, sink)) << sink.error();
    return sink.bytes();
}

Bytes le32(std::uint32_t v) {
    return {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
            static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 24)};
}

Bytes cat(std::initializer_list<Bytes> parts) {
    Bytes all;
    for (const Bytes& p : parts)
        all.insert(all.end(), p.begin(), p.end());
    return all;
}

/// Targa 2.0 extension area (attributes type `attr`) and footer after `pixels_end` bytes.
Bytes tga_tail(std::uint8_t attr, std::uint32_t pixels_end) {
    Bytes ext(495, 0);
    ext[0] = 0xef;
    ext[1] = 0x01;
    ext[494] = attr;
    const std::string sig = "TRUEVISION-XFILE.";
    Bytes footer = cat({le32(pixels_end), le32(0), Bytes(sig.begin(), sig.end()), Bytes{0}});
    return cat({ext, footer});
}

TEST(Tga, GoldenBottomUpBgraWithAlphaBitsAndAttributes) {
    const FormatDesc& tga = *find_format("tga");
    // 1 × 2: the bottom row (y = 0) is written first; origin bit clear (bottom-left).
    const fb::TypedImage im = image_of(T::kRgba, 1, 2, {1, 2, 3, 4, 5, 6, 7, 8});
    const Bytes header = {0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 2, 0, 32, 0x08};
    const Bytes pixels = {3, 2, 1, 4, 7, 6, 5, 8};
    EXPECT_EQ(written(tga, im), cat({header, pixels, tga_tail(4, 26)}));
    WriteOptions straight;
    straight.premultiplied = false;
    EXPECT_EQ(written(tga, im, straight), cat({header, pixels, tga_tail(3, 26)}));
    // RGBE bytes: attributes type 2, "undefined data, retain".
    const fb::TypedImage rgbe = image_of(T::kRgbe, 1, 2, {1, 2, 3, 4, 5, 6, 7, 8});
    EXPECT_EQ(written(tga, rgbe), cat({header, pixels, tga_tail(2, 26)}));
}

TEST(Tga, GoldenRgbIs24BitWithoutAlphaBits) {
    // No alpha: 24-bit B, G, R pixels, descriptor 0 (no attribute bits), attributes type 0.
    const FormatDesc& tga = *find_format("tga");
    const fb::TypedImage im = image_of(T::kRgb, 1, 2, {1, 2, 3, 5, 6, 7});
    const Bytes header = {0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 2, 0, 24, 0};
    const Bytes pixels = {3, 2, 1, 7, 6, 5};
    EXPECT_EQ(written(tga, im), cat({header, pixels, tga_tail(0, 24)}));
}

TEST(Tga, RefusesOtherTypesAndSizes) {
    ByteSink sink;
    EXPECT_FALSE(tga_format().write(test::sample_image(T::kRgba16, 2, 2), {}, sink));
    EXPECT_EQ(sink.error(),
              "format \"tga\" cannot hold type \"rgba_16\" (accepted: rgba, rgbe, rgb)");
    std::string why;
    EXPECT_TRUE(tga_fits(65535, 16383, T::kRgba, why));
    EXPECT_FALSE(tga_fits(65535, 16385, T::kRgba, why));
    EXPECT_NE(why.find("4 GiB"), std::string::npos);
    // Three bytes a pixel: the same size fits without alpha.
    EXPECT_TRUE(tga_fits(65535, 16385, T::kRgb, why));
    EXPECT_FALSE(tga_fits(65535, 21846, T::kRgb, why));
}

Bytes bmp_headers(std::uint32_t file_size, std::uint32_t offset, std::int32_t w, std::int32_t h,
                  std::uint16_t bits, std::uint32_t compression, std::uint32_t image_size,
                  std::uint32_t colours) {
    return cat({{'B', 'M'},
                le32(file_size),
                le32(0),
                le32(offset),
                le32(40),
                le32(static_cast<std::uint32_t>(w)),
                le32(static_cast<std::uint32_t>(h)),
                {1, 0, static_cast<std::uint8_t>(bits), 0},
                le32(compression),
                le32(image_size),
                le32(2835),
                le32(2835),
                le32(colours),
                le32(0)});
}

// Palette of the RLE8 goldens, sorted by colour: black 0, blue 1, green 2, red 3 (B, G, R, 0).
const Bytes kPalette = {0, 0, 0, 0, 255, 0, 0, 0, 0, 255, 0, 0, 0, 0, 255, 0};
constexpr std::uint32_t K = 0x000000, Bl = 0x0000ff, G = 0x00ff00, R = 0xff0000;

fb::TypedImage rgb_of(int w, int h, const std::vector<std::uint32_t>& colours) {
    std::vector<std::uint32_t> v;
    for (std::uint32_t c : colours)
        v.insert(v.end(), {c >> 16 & 255, c >> 8 & 255, c & 255});
    return image_of(T::kRgb, w, h, v);
}

TEST(Bmp, GoldenRle8WithSortedPalette) {
    const FormatDesc& bmp = *find_format("bmp");
    // Bottom row: a run of 3, then an even absolute stretch of 4; top row: a run of 5 and two
    // singles (a stretch shorter than 3 is coded as runs of 1), then end of bitmap alone.
    const fb::TypedImage im = rgb_of(7, 2, {K, K, K, R, G, Bl, K, Bl, Bl, Bl, Bl, Bl, G, R});
    const Bytes data = {3, 0, 0, 4, 3, 2, 1, 0, 0, 0, 5, 1, 1, 2, 1, 3, 0, 1};
    EXPECT_EQ(written(bmp, im),
              cat({bmp_headers(54 + 16 + 18, 70, 7, 2, 8, 1, 18, 4), kPalette, data}));
}

TEST(Bmp, GoldenRle8OddStretchAndLongRuns) {
    const FormatDesc& bmp = *find_format("bmp");
    // An absolute stretch of 3 is padded to a 16-bit boundary.
    const fb::TypedImage three = rgb_of(3, 1, {K, Bl, G});
    const Bytes palette3(kPalette.begin(), kPalette.begin() + 12);
    EXPECT_EQ(written(bmp, three), cat({bmp_headers(54 + 12 + 8, 66, 3, 1, 8, 1, 8, 3), palette3,
                                        Bytes{0, 3, 0, 1, 2, 0, 0, 1}}));
    // Runs of 255 at most: 300 = 255 + 45.
    const fb::TypedImage flat = rgb_of(300, 1, std::vector<std::uint32_t>(300, G));
    EXPECT_EQ(written(bmp, flat), cat({bmp_headers(54 + 4 + 6, 58, 300, 1, 8, 1, 6, 1),
                                       Bytes{0, 255, 0, 0}, Bytes{255, 0, 45, 0, 0, 1}}));
}

TEST(Bmp, MoreThan256ColoursAre24BitRowsPaddedToFourBytes) {
    const FormatDesc& bmp = *find_format("bmp");
    std::vector<std::uint32_t> colours;
    for (std::uint32_t i = 0; i < 257; ++i)
        colours.push_back(i * 0x010203u);
    const Bytes b = written(bmp, rgb_of(257, 1, colours));
    const std::uint32_t row = 772;  // 257 · 3 = 771, padded
    ASSERT_EQ(b.size(), 54 + row);
    EXPECT_EQ(Bytes(b.begin(), b.begin() + 54), bmp_headers(54 + row, 54, 257, 1, 24, 0, row, 0));
    EXPECT_EQ(Bytes(b.begin() + 54 + 3, b.begin() + 54 + 6), (Bytes{3, 2, 1}));  // B, G, R
    EXPECT_EQ(b.back(), 0);                                                      // the pad
}

TEST(Map, GoldenPlanarRowsInHostOrder) {
    if constexpr (std::endian::native != std::endian::little)
        GTEST_SKIP() << "little-endian golden";
    const FormatDesc& map = *find_format("map");
    const fb::TypedImage im = image_of(
        T::kRgba16, 2, 1, {0x0102, 0x0304, 0x0506, 0x0708, 0x1112, 0x1314, 0x1516, 0x1718});
    const std::string type = "rgba_16";
    Bytes name(16, 0);
    std::copy(type.begin(), type.end(), name.begin());
    const Bytes header = cat({{'x', 't', 'I', 'M'},
                              le32(1),
                              le32(2),
                              le32(1),
                              le32(4),
                              le32(2),
                              name,
                              le32(1),
                              le32(0)});
    const Bytes directory = cat({le32(2), le32(1), le32(128), le32(0), le32(16), le32(0)});
    // One row: every pixel's R, then G, B, A (planar), each u16 little-endian.
    const Bytes pixels = {0x02, 0x01, 0x12, 0x11, 0x04, 0x03, 0x14, 0x13,
                          0x06, 0x05, 0x16, 0x15, 0x08, 0x07, 0x18, 0x17};
    EXPECT_EQ(written(map, im), cat({header, directory, Bytes(128 - 72, 0), pixels}));
}

/// `b` as the other byte order would have written it (header, directory, components).
Bytes swapped(Bytes b, int component_bytes) {
    if (b.size() < 48) return b;
    const auto swap_at = [&](std::size_t at, int n) {
        std::uint8_t tmp[8];
        std::memcpy(tmp, b.data() + at, static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i)
            b[at + static_cast<std::size_t>(i)] = tmp[n - 1 - i];
    };
    for (std::size_t at : {0, 4, 8, 12, 16, 20, 40, 44})
        swap_at(at, 4);
    std::uint32_t levels = 0;
    std::memcpy(&levels, &b[40], 4);
    levels = __builtin_bswap32(levels);
    for (std::uint32_t k = 0; k < levels; ++k) {
        const std::size_t e = 48 + 24 * k;
        std::uint64_t offset = 0, size = 0;
        std::memcpy(&offset, &b[e + 8], 8);
        std::memcpy(&size, &b[e + 16], 8);
        swap_at(e, 4);
        swap_at(e + 4, 4);
        swap_at(e + 8, 8);
        swap_at(e + 16, 8);
        for (std::uint64_t i = 0; i < size; i += static_cast<std::uint64_t>(component_bytes))
            swap_at(offset + i, component_bytes);
    }
    return b;
}

TEST(Map, ReadsTheOtherByteOrderAndEveryType) {
    const FormatDesc& map = *find_format("map");
    WriteOptions pyramid;
    pyramid.pyramid = true;
    for (const fb::DataTypeDesc& d : fb::data_types()) {
        if (d.components == 0) continue;  // fbtrace's Cryptomatte and deep types: exr only
        SCOPED_TRACE(std::string(d.name));
        const fb::TypedImage im = test::sample_image(d.id, 5, 3, 7);
        const Bytes mine = written(map, im, pyramid);
        const Bytes other = swapped(mine, fb::component_bytes(d.component));
        if (fb::component_bytes(d.component) > 1) {
            EXPECT_NE(mine, other);
        }
        std::string error;
        for (const Bytes* b : {&mine, &other}) {
            const auto back = read_map(*b, "in.map", error);
            ASSERT_TRUE(back) << error;
            EXPECT_EQ(back->type, fb::canonical_type(d.id));  // an s keyword reads as its a
            EXPECT_EQ(back->bytes, im.bytes);
            EXPECT_EQ(map_levels(*b, "in.map", error), 4);  // 5x3, 3x2, 2x1, 1x1
            const auto top = read_map_level(*b, 3, "in.map", error);
            ASSERT_TRUE(top) << error;
            EXPECT_EQ(top->width, 1);
            EXPECT_EQ(top->height, 1);
        }
    }
}

TEST(Map, PyramidAveragesColoursAndKeepsTheLargestLabel) {
    const FormatDesc& map = *find_format("map");
    WriteOptions pyramid;
    pyramid.pyramid = true;
    // 3 × 3 alpha, bottom row first; level 1 is 2 × 2 with the last row and column repeated.
    const fb::TypedImage a = image_of(T::kA, 3, 3, {0, 10, 200, 20, 30, 100, 1, 2, 3});
    std::string error;
    const Bytes b = written(map, a, pyramid);
    const auto l1 = read_map_level(b, 1, "p.map", error);
    ASSERT_TRUE(l1) << error;
    EXPECT_EQ(l1->bytes, (Bytes{15, 150, 2, 3}));  // (0+10+20+30+2)/4, (200+200+100+100+2)/4, ...
    const auto l2 = read_map_level(b, 2, "p.map", error);
    ASSERT_TRUE(l2) << error;
    EXPECT_EQ(l2->bytes, (Bytes{43}));  // (15 + 150 + 2 + 3 + 2) / 4
    const fb::TypedImage tags = image_of(T::kTag, 2, 2, {5, 0xffffffffu, 1, 16777217});
    const auto t1 = read_map_level(written(map, tags, pyramid), 1, "t.map", error);
    ASSERT_TRUE(t1) << error;
    EXPECT_EQ(t1->uint_at(0, 0, 0), 0xffffffffu);
    // Without the option, one level.
    EXPECT_EQ(map_levels(written(map, a), "a.map", error), 1);
}

TEST(Map, MemoryMappedReadAndErrors) {
    test::TempDir dir;
    const fb::TypedImage im = test::sample_image(T::kRgbaFp, 7, 4, 3);
    ByteSink sink;
    ASSERT_TRUE(sink.open_file(dir / "a.map"));
    ASSERT_TRUE(map_format().write(im, {}, sink));
    ASSERT_TRUE(sink.commit());
    std::string error;
    const auto back = read_map_file(dir / "a.map", 0, error);
    ASSERT_TRUE(back) << error;
    EXPECT_EQ(back->bytes, im.bytes);
    EXPECT_FALSE(read_map_file(dir / "missing.map", 0, error));
    EXPECT_NE(error.find("missing.map: cannot open: No such file"), std::string::npos) << error;
    Bytes b = written(*find_format("map"), im);
    EXPECT_TRUE(sniff_map(b));
    EXPECT_FALSE(read_map_level(b, 1, "a.map", error));
    EXPECT_EQ(error, "a.map: offset 40: no level 1 (the file has 1)");
    b.resize(b.size() - 1);
    EXPECT_FALSE(read_map(b, "a.map", error));
    EXPECT_NE(error.find("a.map: offset 56: file truncated: level 0 ends at"), std::string::npos)
        << error;
    b[24] = 'q';
    EXPECT_FALSE(read_map(b, "a.map", error));
    EXPECT_EQ(error.substr(0, 37), "a.map: offset 24: unknown data type \"");
    EXPECT_FALSE(read_map(Bytes{1, 2, 3}, "a.map", error));
    EXPECT_EQ(error, "a.map: offset 3: file truncated: 3 bytes, a map header has 48");
}

}  // namespace
}  // namespace fbtrace::output
