// exr's `compress` modes and png's `quality` levels: lossless ones decode to the values written,
// lossy exr ones within a tolerance, and every file's header names its compression.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "framebuffers/half.h"
#include "output/formats/format.h"
#include "tests/output/rle_rows.h"

namespace fbtrace::output {
namespace {

/// Writes `image` as format `keyword` with `options`; the file's bytes.
std::vector<std::uint8_t> written(std::string_view keyword, const fb::TypedImage& image,
                                  const WriteOptions& options) {
    const FormatDesc* f = find_format(keyword);
    EXPECT_NE(f, nullptr);
    ByteSink sink;
    EXPECT_TRUE(f && f->write(image, options, sink)) << sink.error();
    return sink.bytes();
}

fb::TypedImage read_back(std::string_view keyword, const std::vector<std::uint8_t>& bytes) {
    std::string error;
    std::optional<fb::TypedImage> image = find_format(keyword)->read(bytes, "t", error);
    EXPECT_TRUE(image.has_value()) << error;
    return image ? *image : fb::TypedImage{};
}

TEST(ExrCompress, EveryModeRoundTripsAndNamesItself) {
    const fb::TypedImage image = test::rle_edge_image(fb::DataTypeId::kRgbaH, 300, 40);
    const FormatDesc& exr = *find_format("exr");
    for (std::string_view mode : exr.compress_modes) {
        WriteOptions o;
        o.compress = mode;
        const std::vector<std::uint8_t> bytes = written("exr", image, o);
        const fb::TypedImage back = read_back("exr", bytes);
        ASSERT_EQ(back.type, image.type) << mode;
        EXPECT_EQ(file_layout(exr, bytes).compression, mode == "none" ? "--" : mode);
        const bool lossy = mode == "pxr24" || mode.starts_with("b44") || mode.starts_with("dwa");
        if (!lossy) {
            EXPECT_EQ(back.bytes, image.bytes) << mode;
            continue;
        }
        double worst = 0;
        for (int y = 0; y < image.height; ++y)
            for (int x = 0; x < image.width; ++x)
                for (int c = 0; c < 4; ++c)
                    worst = std::max<double>(
                        worst, std::fabs(back.float_at(x, y, c) - image.float_at(x, y, c)));
        EXPECT_LT(worst, 0.1) << mode;  // the values are 0..1: dwa's 8x8 blocks blur edges
    }
}

TEST(ExrCompress, TheDefaultIsPizAndLossless) {
    const fb::TypedImage image = test::rle_edge_image(fb::DataTypeId::kRgbaFp, 200, 30);
    const std::vector<std::uint8_t> bytes = written("exr", image, {});
    EXPECT_EQ(file_layout(*find_format("exr"), bytes).compression, "piz");
    EXPECT_EQ(read_back("exr", bytes).bytes, image.bytes);
}

TEST(PngQuality, EveryLevelDecodesToTheSameValues) {
    for (fb::DataTypeId t : {fb::DataTypeId::kRgb, fb::DataTypeId::kRgba16}) {
        const fb::TypedImage image = test::rle_edge_image(t, 300, 40);
        std::vector<std::uint8_t> smallest;
        for (std::optional<int> q : {std::optional<int>{}, std::optional<int>{1},
                                     std::optional<int>{50}, std::optional<int>{100}}) {
            WriteOptions o;
            o.quality = q;
            const std::vector<std::uint8_t> bytes = written("png", image, o);
            EXPECT_EQ(read_back("png", bytes).bytes, image.bytes) << q.value_or(0);
            if (q == 100) smallest = bytes;
            if (q == 1) {
                EXPECT_GT(bytes.size(), image.bytes.size());  // level 0 stores
            }
        }
        EXPECT_LT(smallest.size(), image.bytes.size());
    }
}

}  // namespace
}  // namespace fbtrace::output
