// Byte-exact goldens, reader errors and limits of the mental images formats and of `null`.
#include "output/formats/mi_image.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "tests/output/images.h"
#include "tests/output/oracle.h"
#include "tests/support/test_support.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;
using Bytes = std::vector<std::uint8_t>;

using test::image_of;

Bytes write(std::string_view format, const fb::TypedImage& im) {
    const FormatDesc* f = find_format(format);
    EXPECT_NE(f, nullptr) << format;
    ByteSink sink;
    EXPECT_TRUE(f && f->write(im, {}, sink)) << sink.error();
    return sink.bytes();
}

std::string read_error(std::string_view format, const Bytes& bytes) {
    std::string error;
    EXPECT_FALSE(find_format(format)->read(bytes, "in/file.mi", error)) << format;
    return error;
}

struct Golden {
    const char* name;
    const char* format;
    fb::TypedImage image;
    Bytes expected;
};

// Float bit patterns used below: 1.0 3F800000, -2.0 C0000000, 0.5 3F000000, 2.0 40000000.
constexpr std::uint32_t kOne = 0x3f800000, kMinusTwo = 0xc0000000, kHalf = 0x3f000000,
                        kTwo = 0x40000000;

std::vector<Golden> goldens() {
    return {
        // 2 × 2: the bottom row (y = 0) comes first; RGBA interleaved.
        {"ct rgba",
         "ct",
         image_of(T::kRgba, 2, 2, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}),
         {3, 0, 0, 2, 0, 2, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}},
        // RGBE bytes stored as RGBA, magic 3 (seed: RGBE in any 8-bit RGBA format).
        {"ct rgbe",
         "ct",
         image_of(T::kRgbe, 1, 2, {128, 64, 32, 129, 255, 0, 7, 144}),
         {3, 0, 0, 1, 0, 2, 0, 0, 128, 64, 32, 129, 255, 0, 7, 144}},
        {"ct rgba_16",
         "ct",
         image_of(T::kRgba16, 1, 2, {0x0102, 0x0304, 0xfffe, 0, 0xa0b0, 1, 2, 0x8000}),
         {6,    0,    0, 1, 0,    2,    0, 0, 0x01, 0x02, 0x03, 0x04,
          0xff, 0xfe, 0, 0, 0xa0, 0xb0, 0, 1, 0,    2,    0x80, 0}},
        {"ct rgba_fp",
         "ct",
         image_of(T::kRgbaFp, 1, 1, {kOne, kMinusTwo, kHalf, 0}),
         {11, 0, 0, 1, 0, 1, 0, 0, 0x3f, 0x80, 0, 0, 0xc0, 0, 0, 0, 0x3f, 0, 0, 0, 0, 0, 0, 0}},
        {"st a",
         "st",
         image_of(T::kA, 3, 1, {0, 0x80, 0xff}),
         {4, 0, 0, 3, 0, 1, 0, 0, 0, 0x80, 0xff}},
        {"st a_16",
         "st",
         image_of(T::kA16, 1, 2, {0x1234, 0xabcd}),
         {7, 0, 0, 1, 0, 2, 0, 0, 0x12, 0x34, 0xab, 0xcd}},
        {"st a_fp",
         "st",
         image_of(T::kAFp, 1, 1, {kHalf}),
         {15, 0, 0, 1, 0, 1, 0, 0, 0x3f, 0, 0, 0}},
        {"st coverage",
         "st",
         image_of(T::kCoverage, 2, 1, {kOne, kHalf}),
         {15, 0, 0, 2, 0, 1, 0, 0, 0x3f, 0x80, 0, 0, 0x3f, 0, 0, 0}},
        {"vt vta",
         "vt",
         image_of(T::kVta, 2, 1, {0x8000, 0x0102, 0xffff, 0}),
         {5, 0, 0, 2, 0, 1, 0, 0, 0x80, 0, 0x01, 0x02, 0xff, 0xff, 0, 0}},
        {"wt vts",
         "wt",
         image_of(T::kVts, 1, 1, {0x0a0b, 0x0c0d}),
         {16, 0, 0, 1, 0, 1, 0, 0, 0x0a, 0x0b, 0x0c, 0x0d}},
        // Depth: positive distance, 0 = no hit.
        {"zt z",
         "zt",
         image_of(T::kZ, 1, 2, {kTwo, 0}),
         {8, 0, 0, 1, 0, 2, 0, 0, 0x40, 0, 0, 0, 0, 0, 0, 0}},
        {"nt n", "nt", image_of(T::kN, 1, 1, {0, kOne, kMinusTwo}), {9, 0, 0,    1, 0, 1,    0,
                                                                     0, 0, 0,    0, 0, 0x3f, 0x80,
                                                                     0, 0, 0xc0, 0, 0, 0}},
        {"mt m", "mt", image_of(T::kM, 1, 1, {kHalf, 0, kOne}), {12, 0,    0,    1,    0, 1, 0,
                                                                 0,  0x3f, 0,    0,    0, 0, 0,
                                                                 0,  0,    0x3f, 0x80, 0, 0}},
        // Labels above 2^24 and the largest one, big-endian u32.
        {"tt tag",
         "tt",
         image_of(T::kTag, 2, 1, {0x01000001, 0xffffffff}),
         {10, 0, 0, 2, 0, 1, 0, 0, 0x01, 0, 0, 0x01, 0xff, 0xff, 0xff, 0xff}},
        // Width 9: two bytes a row, MSB first, the 7 padding bits zero; bottom row first.
        //   row 0: 1 0 1 0 0 0 0 1 | 1  -> A1 80
        //   row 1: 0 1 1 1 1 1 1 1 | 0  -> 7F 00
        {"bit bit",
         "bit",
         image_of(T::kBit, 9, 2, {1, 0, 1, 0, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 1, 1, 1, 0}),
         {13, 0, 0, 9, 0, 2, 0, 0, 0xa1, 0x80, 0x7f, 0x00}},
        {"ht rgbe",
         "ht",
         image_of(T::kRgbe, 2, 1, {128, 64, 32, 129, 255, 0, 0, 144}),
         {14, 0, 0, 2, 0, 1, 0, 0, 128, 64, 32, 129, 255, 0, 0, 144}},
    };
}

TEST(MiImage, GoldenBytes) {
    for (const Golden& g : goldens()) {
        SCOPED_TRACE(g.name);
        EXPECT_EQ(write(g.format, g.image), g.expected);
        std::string error;
        const std::optional<fb::TypedImage> back =
            find_format(g.format)->read(g.expected, "golden", error);
        ASSERT_TRUE(back) << error;
        EXPECT_EQ(back->bytes, g.image.bytes);
        EXPECT_EQ(back->type, g.image.type == T::kRgbe && std::string_view(g.format) == "ct"
                                  ? T::kRgba
                              : g.image.type == T::kCoverage ? T::kAFp
                                                             : g.image.type);
    }
}

TEST(MiImage, GoldensCoverEveryPairOfTheMentalImagesFormats) {
    std::set<std::pair<std::string_view, T>> covered;
    for (const Golden& g : goldens())
        covered.insert({g.format, g.image.type});
    const std::set<std::string_view> mi = {"ct", "st", "vt", "wt",  "zt",
                                           "nt", "mt", "tt", "bit", "ht"};
    for (const FormatDesc& f : formats())
        for (T t : f.types)
            if (f.read && mi.count(f.keyword)) {
                EXPECT_TRUE(covered.count({f.keyword, t}))
                    << f.keyword << " " << fb::data_type(t).name;
            }
}

TEST(MiImage, ReaderTypesFollowTheMagic) {
    const auto type_of = [](std::string_view format, std::uint8_t magic) {
        Bytes b = {magic, 0, 0, 1, 0, 1, 0, 0};
        b.resize(8 + 16);  // room for the largest pixel (float RGBA)
        std::string error;
        const std::optional<fb::TypedImage> im = find_format(format)->read(b, "f", error);
        EXPECT_TRUE(im) << error;
        return im ? im->type : T::kRgba;
    };
    EXPECT_EQ(type_of("ct", 11), T::kRgbaFp);
    EXPECT_EQ(type_of("st", 15), T::kAFp);  // coverage and a_fp share magic 15
    EXPECT_EQ(type_of("wt", 16), T::kVts);
    EXPECT_EQ(type_of("wt", 5), T::kVts);  // the seed's magic for wt
    EXPECT_EQ(type_of("vt", 5), T::kVta);
}

TEST(MiImage, ReaderErrorsNameThePathAndOffset) {
    EXPECT_EQ(read_error("ct", {42, 0, 0, 1, 0, 1, 0, 0, 1, 2, 3, 4}),
              "in/file.mi: offset 0: unknown mental images magic 42");
    EXPECT_EQ(read_error("ct", {4, 0, 0, 1, 0, 1, 0, 0, 1}),
              "in/file.mi: offset 0: mental images magic 4 is a \"st\" file, not \"ct\"");
    EXPECT_EQ(read_error("vt", {16, 0, 0, 1, 0, 1, 0, 0, 1, 2, 3, 4}),
              "in/file.mi: offset 0: mental images magic 16 is a \"wt\" file, not \"vt\"");
    EXPECT_EQ(read_error("ct", {3, 0, 0, 1}),
              "in/file.mi: offset 4: file truncated: 4 bytes, a mental images header has 8");
    EXPECT_EQ(read_error("ct", {}),
              "in/file.mi: offset 0: file truncated: 0 bytes, a mental images header has 8");
    EXPECT_EQ(read_error("ct", {3, 0, 0, 2, 0, 1, 0, 0, 1, 2, 3, 4, 5, 6, 7}),
              "in/file.mi: offset 15: file truncated: 2 x 1 pixels of type \"rgba\" need 16 "
              "bytes, the file has 15");
    EXPECT_EQ(read_error("bit", {13, 0, 0, 9, 0, 2, 0, 0, 0xff, 0xff, 0xff}),
              "in/file.mi: offset 11: file truncated: 9 x 2 pixels of type \"bit\" need 12 "
              "bytes, the file has 11");
    EXPECT_EQ(read_error("zt", {8, 0, 0, 0, 0, 1, 0, 0}), "in/file.mi: offset 2: zero width");
    EXPECT_EQ(read_error("zt", {8, 0, 0, 1, 0, 0, 0, 0}), "in/file.mi: offset 4: zero height");
    EXPECT_EQ(read_error("st", {4, 1, 0, 1, 0, 1, 0, 0, 0}),
              "in/file.mi: offset 1: expected 0 in the header, found 1");
    EXPECT_EQ(read_error("st", {4, 0, 0, 1, 0, 1, 0, 9, 0}),
              "in/file.mi: offset 7: expected 0 in the header, found 9");
}

TEST(MiImage, ReaderIgnoresBytesAfterThePixels) {
    std::string error;
    const Bytes b = {4, 0, 0, 1, 0, 1, 0, 0, 0x80, 0xde, 0xad};
    const std::optional<fb::TypedImage> im = find_format("st")->read(b, "f", error);
    ASSERT_TRUE(im) << error;
    EXPECT_EQ(im->bytes, Bytes{0x80});
}

TEST(MiImage, SniffRecognisesOnlyItsOwnMagic) {
    const Bytes ct = {3, 0, 0, 1, 0, 1, 0, 0};
    EXPECT_TRUE(find_format("ct")->sniff(ct));
    EXPECT_FALSE(find_format("st")->sniff(ct));
    EXPECT_FALSE(find_format("ct")->sniff(Bytes{3, 0, 0, 1, 0, 1, 0}));     // short
    EXPECT_FALSE(find_format("ct")->sniff(Bytes{3, 0, 0, 0, 0, 1, 0, 0}));  // zero width
    EXPECT_FALSE(find_format("ct")->sniff(Bytes{3, 0, 0, 1, 0, 1, 0, 1}));  // reserved
    EXPECT_TRUE(find_format("wt")->sniff(Bytes{5, 0, 0, 1, 0, 1, 0, 0}));
}

TEST(MiImage, RefusesImagesBeyond65535) {
    ByteSink sink;
    fb::TypedImage wide;
    wide.allocate(T::kBit, kMiMaxDimension + 1, 1);
    EXPECT_FALSE(find_format("bit")->write(wide, {}, sink));
    EXPECT_EQ(sink.error(),
              "cannot write a 65536 x 1 image as \"bit\": mental images formats hold 1 to 65535 "
              "pixels in each direction");
    EXPECT_EQ(find_format("bit")->max_dimension, 65535);
    ByteSink tall;
    fb::TypedImage t;
    t.allocate(T::kA, 1, 70000);
    EXPECT_FALSE(find_format("st")->write(t, {}, tall));
    EXPECT_NE(tall.error().find("65535"), std::string::npos);
    // The largest width still fits.
    ByteSink ok;
    wide.allocate(T::kBit, kMiMaxDimension, 1);
    EXPECT_TRUE(find_format("bit")->write(wide, {}, ok)) << ok.error();
    EXPECT_EQ(ok.bytes().size(), 8u + 8192u);
}

TEST(MiImage, RefusesEmptyImagesAndForeignTypes) {
    ByteSink empty;
    fb::TypedImage none;
    none.allocate(T::kRgba, 0, 3);
    EXPECT_FALSE(find_format("ct")->write(none, {}, empty));
    ByteSink wrong;
    EXPECT_FALSE(find_format("ct")->write(test::sample_image(T::kA, 1, 1), {}, wrong));
    EXPECT_EQ(wrong.error(),
              "format \"ct\" cannot hold type \"a\" (accepted: rgba, rgba_16, rgba_fp, rgbe)");
}

TEST(Null, LeavesNoFile) {
    test::TempDir dir;
    ByteSink sink;
    ASSERT_TRUE(sink.open_file(dir / "discard.null"));
    const FormatDesc* null = find_format("null");
    for (T t : {T::kRgba, T::kZ, T::kTag})
        EXPECT_TRUE(null->write(test::sample_image(t, 3, 2), {}, sink)) << sink.error();
    EXPECT_TRUE(sink.commit());
    EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace fbtrace::output
