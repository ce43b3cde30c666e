// EXR channel names and metadata text come from the buffer-kind table.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "framebuffers/buffer_kind.h"
#include "framebuffers/plan.h"
#include "output/byte_sink.h"
#include "output/formats/exr.h"

namespace fbtrace::output {
namespace {

using fb::BufferId;
using fb::DataTypeId;

bool file_holds(const std::vector<std::uint8_t>& bytes, const std::string& text) {
    return std::search(bytes.begin(), bytes.end(), text.begin(), text.end()) != bytes.end();
}

TEST(ExrNaming, ChannelPrefixesAreTheTablesLayers) {
    struct Case {
        BufferId buffer;
        DataTypeId type;
        std::vector<std::string> suffixes;
    };
    const Case cases[] = {
        {BufferId::kZ, DataTypeId::kZ, {""}},
        {BufferId::kN, DataTypeId::kN, {"X", "Y", "Z"}},
        {BufferId::kM, DataTypeId::kM, {"X", "Y", "Z"}},
        {BufferId::kTag, DataTypeId::kTag, {""}},
        {BufferId::kCoverage, DataTypeId::kCoverage, {""}},
        {BufferId::kFb2, DataTypeId::kRgbaFp, {"R", "G", "B", "A"}},
    };
    for (const Case& c : cases) {
        const std::string layer(fb::buffer_kind(c.buffer).exr_layer);
        std::vector<std::string> want;
        for (const std::string& s : c.suffixes)
            want.push_back(s.empty() ? layer : layer + "." + s);
        EXPECT_EQ(exr_channel_names(c.buffer, c.type, fb::UserContent::kMaterial), want) << layer;
    }
    // rgba's layer is bare R G B A; a user buffer with a content takes the content's name.
    EXPECT_EQ(fb::buffer_kind(BufferId::kRgba).exr_layer, "");
    EXPECT_EQ(exr_channel_names(BufferId::kRgba, DataTypeId::kRgba, fb::UserContent::kMaterial),
              (std::vector<std::string>{"R", "G", "B", "A"}));
    EXPECT_EQ(exr_channel_names(BufferId::kFb0, DataTypeId::kRgb, fb::UserContent::kAlbedo),
              (std::vector<std::string>{"albedo.R", "albedo.G", "albedo.B"}));
}

TEST(ExrNaming, MetadataTextIsTheTablesConvention) {
    fb::TypedImage depth, label, cover, colour, user;
    depth.allocate(DataTypeId::kZ, 2, 2);
    label.allocate(DataTypeId::kTag, 2, 2);
    cover.allocate(DataTypeId::kCoverage, 2, 2);
    colour.allocate(DataTypeId::kRgbaH, 2, 2);
    user.allocate(DataTypeId::kRgbFp, 2, 2);
    const Layer layers[] = {
        {BufferId::kRgba, fb::Interp::kInterpolate, fb::UserContent::kMaterial, &colour},
        {BufferId::kZ, fb::Interp::kLast, fb::UserContent::kMaterial, &depth},
        {BufferId::kTag, fb::Interp::kLast, fb::UserContent::kMaterial, &label},
        {BufferId::kCoverage, fb::Interp::kLast, fb::UserContent::kMaterial, &cover},
        {BufferId::kFb1, fb::Interp::kInterpolate, fb::UserContent::kUv, &user},
    };
    ByteSink sink;
    ASSERT_TRUE(exr_format().write_layers(layers, WriteOptions{}, sink)) << sink.error();
    const std::vector<std::uint8_t>& bytes = sink.bytes();
    const auto text = [](std::string_view type, std::string_view buffer, std::string_view rest) {
        return "type=" + std::string(type) + "; buffer=" + std::string(buffer) + "; " +
               std::string(rest);
    };
    EXPECT_TRUE(file_holds(bytes, "fbtrace/RGBA"));
    EXPECT_TRUE(file_holds(
        bytes, text("rgba_h", "+rgba", fb::buffer_kind(BufferId::kRgba).exr_convention)));
    EXPECT_TRUE(file_holds(bytes, "fbtrace/Z"));
    EXPECT_TRUE(file_holds(bytes, text("z", "-z", fb::buffer_kind(BufferId::kZ).exr_convention)));
    EXPECT_TRUE(
        file_holds(bytes, text("tag", "-tag", fb::buffer_kind(BufferId::kTag).exr_convention)));
    EXPECT_TRUE(file_holds(
        bytes, text("coverage", "-coverage", fb::buffer_kind(BufferId::kCoverage).exr_convention)));
    EXPECT_TRUE(file_holds(bytes, "fbtrace/uv"));
    EXPECT_TRUE(
        file_holds(bytes, text("rgb_fp", "+fb1", fb::content_meaning(fb::UserContent::kUv))));
}

}  // namespace
}  // namespace fbtrace::output
