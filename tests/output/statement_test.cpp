// Tests of type-list parsing ("+rgba,-z,fb2") and default modes (SPEC.md §3, seed).
#include "output/statement.h"

#include <gtest/gtest.h>

namespace fbtrace::output {
namespace {

using fb::BufferId;
using fb::DataTypeId;
using fb::Interp;

const SourceLoc kLoc{"scene.mi", 7, 12};

fb::UserBufferDecls decls() {
    fb::UserBufferDecls user{};
    user[2] = {true, DataTypeId::kN, Interp::kLast, fb::UserContent::kNg};
    user[5] = {true, DataTypeId::kRgbaFp, Interp::kInterpolate, fb::UserContent::kAlbedo};
    return user;
}

std::vector<TypeItem> parse_ok(const std::string& text) {
    Diagnostics diags;
    const std::optional<std::vector<TypeItem>> items = parse_type_list(text, decls(), kLoc, diags);
    EXPECT_TRUE(items.has_value()) << text << "\n" << diags.format();
    EXPECT_FALSE(diags.has_errors());
    return items ? *items : std::vector<TypeItem>{};
}

std::string parse_error(const std::string& text) {
    Diagnostics diags;
    EXPECT_FALSE(parse_type_list(text, decls(), kLoc, diags).has_value()) << text;
    return diags.format();
}

struct ItemCase {
    const char* text;
    BufferId buffer;
    DataTypeId type;
    Interp mode;
    bool explicit_mode;
};

TEST(TypeList, SingleItems) {
    const ItemCase cases[] = {
        {"rgba", BufferId::kRgba, DataTypeId::kRgba, Interp::kInterpolate, false},
        {"-rgba_16", BufferId::kRgba, DataTypeId::kRgba16, Interp::kLast, true},
        {"z", BufferId::kZ, DataTypeId::kZ, Interp::kLast, false},
        {"+z", BufferId::kZ, DataTypeId::kZ, Interp::kInterpolate, true},
        {"n", BufferId::kN, DataTypeId::kN, Interp::kLast, false},
        {"m", BufferId::kM, DataTypeId::kM, Interp::kLast, false},
        {"tag", BufferId::kTag, DataTypeId::kTag, Interp::kLast, false},
        {"+tag", BufferId::kTag, DataTypeId::kTag, Interp::kInterpolate, true},
        {"coverage", BufferId::kCoverage, DataTypeId::kCoverage, Interp::kLast, false},
        {"a", BufferId::kRgba, DataTypeId::kA, Interp::kInterpolate, false},
        {"s_fp", BufferId::kRgba, DataTypeId::kSFp, Interp::kInterpolate, false},
        {"vta", BufferId::kRgba, DataTypeId::kVta, Interp::kInterpolate, false},
        {"bit", BufferId::kRgba, DataTypeId::kBit, Interp::kInterpolate, false},
        {"rgbe", BufferId::kRgba, DataTypeId::kRgbe, Interp::kInterpolate, false},
        // User buffers take their declared type and mode; a sign overrides the mode.
        {"fb2", BufferId::kFb2, DataTypeId::kN, Interp::kLast, false},
        {"+fb2", BufferId::kFb2, DataTypeId::kN, Interp::kInterpolate, true},
        {"fb5", BufferId::kFb5, DataTypeId::kRgbaFp, Interp::kInterpolate, false},
        {"-fb5", BufferId::kFb5, DataTypeId::kRgbaFp, Interp::kLast, true},
    };
    for (const ItemCase& c : cases) {
        const std::vector<TypeItem> items = parse_ok(c.text);
        ASSERT_EQ(items.size(), 1u) << c.text;
        EXPECT_EQ(items[0].buffer, c.buffer) << c.text;
        EXPECT_EQ(items[0].type, c.type) << c.text;
        EXPECT_EQ(items[0].mode, c.mode) << c.text;
        EXPECT_EQ(items[0].explicit_mode, c.explicit_mode) << c.text;
        EXPECT_EQ(items[0].text, c.text);
    }
}

TEST(TypeList, CommaListsWithSpaces) {
    const std::vector<TypeItem> items = parse_ok(" +rgba , -z,fb2 ,  tag");
    ASSERT_EQ(items.size(), 4u);
    EXPECT_EQ(items[0].type, DataTypeId::kRgba);
    EXPECT_EQ(items[0].text, "+rgba");
    EXPECT_EQ(items[1].buffer, BufferId::kZ);
    EXPECT_EQ(items[1].mode, Interp::kLast);
    EXPECT_EQ(items[2].buffer, BufferId::kFb2);
    EXPECT_EQ(items[3].buffer, BufferId::kTag);
    EXPECT_TRUE(parse_ok("").empty());
    EXPECT_TRUE(parse_ok("  ").empty());
}

TEST(TypeList, Errors) {
    EXPECT_EQ(parse_error("fb3"),
              "scene.mi:7:12: error: user frame buffer fb3 is not declared (options: frame "
              "buffer 3 \"type\")\n");
    EXPECT_EQ(parse_error("+rgbx,z"),
              "scene.mi:7:12: error: unknown data type \"rgbx\" in type list \"+rgbx,z\"\n");
    EXPECT_EQ(parse_error("fb8"),
              "scene.mi:7:12: error: user frame buffer fb8 does not exist (fb0 to fb7)\n");
    EXPECT_EQ(parse_error("fb99999999999"),
              "scene.mi:7:12: error: user frame buffer fb99999999999 does not exist (fb0 to "
              "fb7)\n");
    EXPECT_EQ(parse_error("rgba,,z"),
              "scene.mi:7:12: error: type list \"rgba,,z\" has an item without a type\n");
    EXPECT_EQ(parse_error("+"),
              "scene.mi:7:12: error: type list \"+\" has an item without a type\n");
    EXPECT_NE(parse_error("RGBA").find("unknown data type \"RGBA\""), std::string::npos);
    EXPECT_NE(parse_error("fb").find("unknown data type \"fb\""), std::string::npos);
    EXPECT_NE(parse_error("fb2x").find("unknown data type \"fb2x\""), std::string::npos);
    EXPECT_NE(parse_error("+ rgba").find("unknown data type \" rgba\""), std::string::npos);
}

TEST(TypeList, ReportsEveryBadItem) {
    Diagnostics diags;
    EXPECT_FALSE(parse_type_list("foo,rgba,fb0,bar", decls(), kLoc, diags));
    EXPECT_EQ(diags.error_count(), 3);
    EXPECT_TRUE(diags.contains("\"foo\""));
    EXPECT_TRUE(diags.contains("fb0 is not declared"));
    EXPECT_TRUE(diags.contains("\"bar\""));
}

TEST(DefaultMode, InterpolatesColourOnly) {
    for (const fb::DataTypeDesc& d : fb::data_types()) {
        const Interp want = d.buffer == BufferId::kRgba ? Interp::kInterpolate : Interp::kLast;
        EXPECT_EQ(default_mode(d.id), want) << d.name;
    }
    EXPECT_EQ(default_mode(DataTypeId::kA16), Interp::kInterpolate);
    EXPECT_EQ(default_mode(DataTypeId::kZ), Interp::kLast);
    EXPECT_EQ(default_mode(DataTypeId::kTag), Interp::kLast);
}

}  // namespace
}  // namespace fbtrace::output
