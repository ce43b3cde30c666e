// Tests of output-statement validation and of plan building (SPEC.md §1, §3).
#include "output/validate.h"

#include <gtest/gtest.h>

#include "output/plan_builder.h"

namespace fbtrace::output {
namespace {

using fb::BufferId;
using fb::DataTypeId;
using fb::Interp;
using fb::Precision;

OutputStatement file(std::string type, std::string format, std::string name, int line = 3) {
    OutputStatement s;
    s.kind = StatementKind::kFile;
    s.type_text = std::move(type);
    s.format = std::move(format);
    s.file = std::move(name);
    s.loc = {"a.mi", line, 5};
    s.type_loc = {"a.mi", line, 12};
    return s;
}

OutputStatement shader(std::string type, std::string name) {
    OutputStatement s;
    s.kind = StatementKind::kShader;
    s.type_text = std::move(type);
    s.shader = std::move(name);
    ParamValue two;
    two.number = 2.0;
    Param gain;
    gain.name = "gain";
    gain.values.push_back(two);
    s.params.push_back(gain);
    s.loc = {"a.mi", 9, 5};
    return s;
}

OutputStatement clear() {
    OutputStatement s;
    s.kind = StatementKind::kClear;
    return s;
}

fb::UserBufferDecls decls() {
    fb::UserBufferDecls user{};
    user[1] = {true, DataTypeId::kRgbaFp, Interp::kInterpolate, fb::UserContent::kDiffuse};
    user[2] = {true, DataTypeId::kN, Interp::kLast, fb::UserContent::kNg};
    user[4] = {true, DataTypeId::kA16, Interp::kInterpolate, fb::UserContent::kMaterial};
    return user;
}

struct Validated {
    bool ok;
    std::vector<ResolvedStatement> out;
    Diagnostics diags;
};

Validated validate(const std::vector<OutputStatement>& statements) {
    Validated v;
    v.ok = validate_statements(statements, decls(), 64, 48, v.diags, v.out);
    return v;
}

/// The single error a statement list gives, formatted as the tools print it.
std::string error_of(const std::vector<OutputStatement>& statements) {
    Validated v = validate(statements);
    EXPECT_FALSE(v.ok);
    EXPECT_EQ(v.diags.error_count(), 1) << v.diags.format();
    return v.diags.format();
}

TEST(Validate, FileStatementWithoutTypeGetsTheDefault) {
    Validated v = validate({file("", "zt", "depth.zt"), file("", "ct", "img.ct")});
    ASSERT_TRUE(v.ok) << v.diags.format();
    ASSERT_EQ(v.out.size(), 2u);
    ASSERT_EQ(v.out[0].items.size(), 1u);
    EXPECT_EQ(v.out[0].items[0].type, DataTypeId::kZ);
    EXPECT_EQ(v.out[0].items[0].buffer, BufferId::kZ);
    EXPECT_EQ(v.out[0].items[0].mode, Interp::kLast);
    EXPECT_EQ(v.out[0].format, find_format("zt"));
    EXPECT_EQ(v.out[1].items[0].type, DataTypeId::kRgba);
    EXPECT_EQ(v.out[1].items[0].mode, Interp::kInterpolate);
    EXPECT_EQ(v.out[1].statement.file, "img.ct");
}

TEST(Validate, ExplicitTypesAndUserBuffers) {
    Validated v = validate({file("-rgba_16", "ct", "a.ct"), file("coverage", "st", "c.st"),
                            file("fb4", "st", "u.st"), file("+fb2", "nt", "n.nt")});
    ASSERT_TRUE(v.ok) << v.diags.format();
    ASSERT_EQ(v.out.size(), 4u);
    EXPECT_EQ(v.out[0].items[0].mode, Interp::kLast);
    EXPECT_EQ(v.out[1].items[0].buffer, BufferId::kCoverage);
    EXPECT_EQ(v.out[2].items[0].buffer, BufferId::kFb4);
    EXPECT_EQ(v.out[2].items[0].type, DataTypeId::kA16);
    EXPECT_EQ(v.out[3].items[0].mode, Interp::kInterpolate);
}

TEST(Validate, ErrorMessages) {
    EXPECT_EQ(error_of({file("", "xyz", "f")}),
              "a.mi:3:5: error: unknown format \"xyz\" (known: rla, rlb, pic, Zpic, alias, rgb, "
              "jpg, tif, tifu, iff, picture, hdr, ppm, tga, bmp, qntpal, qntntsc, ct, st, vt, wt, "
              "zt, nt, mt, tt, bit, ht, map, null, exr, png)\n");
    EXPECT_EQ(error_of({file("rgba", "zt", "f.zt")}),
              "a.mi:3:5: error: \"zt\" does not accept type \"rgba\" (accepted: z)\n");
    EXPECT_EQ(error_of({file("rgb", "ct", "f.ct")}),
              "a.mi:3:5: error: \"ct\" does not accept type \"rgb\" (accepted: rgba, rgba_16, "
              "rgba_fp, rgbe)\n");
    EXPECT_EQ(error_of({file("fb1", "zt", "f.zt")}),
              "a.mi:3:5: error: \"zt\" does not accept type \"rgba_fp\" of fb1 (accepted: z)\n");
    EXPECT_EQ(error_of({file("rgba,rgba_16", "ct", "f.ct")}),
              "a.mi:3:12: error: format \"ct\" writes one type per file, but \"rgba,rgba_16\" "
              "names 2 (formats that hold several: iff, exr)\n");
    EXPECT_EQ(error_of({file("z", "zt", "")}),
              "a.mi:3:5: error: output to format \"zt\" has an empty file name\n");
    EXPECT_EQ(error_of({file("fb3", "ct", "f.ct")}),
              "a.mi:3:12: error: user frame buffer fb3 is not declared (options: frame buffer 3 "
              "\"type\")\n");
    EXPECT_EQ(error_of({file("rgbx", "ct", "f.ct")}),
              "a.mi:3:12: error: unknown data type \"rgbx\" in type list \"rgbx\"\n");
}

TEST(Validate, ReportsAllErrorsTogether) {
    Validated v = validate({file("rgba", "zt", "a", 1), file("z", "zt", "ok.zt", 2),
                            file("", "nope", "", 3), file("rgba,z", "ct", "b", 4)});
    EXPECT_FALSE(v.ok);
    // zt/rgba; nope + empty name; two items + z not accepted by ct.
    EXPECT_EQ(v.diags.error_count(), 5) << v.diags.format();
    ASSERT_EQ(v.out.size(), 1u);  // the valid statement is kept
    EXPECT_EQ(v.out[0].statement.file, "ok.zt");
    const std::string text = v.diags.format();
    EXPECT_NE(text.find("a.mi:1:5:"), std::string::npos);
    EXPECT_NE(text.find("a.mi:4:12:"), std::string::npos);
}

TEST(Validate, ShaderStatementsAreKeptWithTheirParameters) {
    Validated v = validate({shader("+rgba,-z", "my_filter"), file("", "ct", "x.ct")});
    ASSERT_TRUE(v.ok) << v.diags.format();
    ASSERT_EQ(v.out.size(), 2u);
    EXPECT_EQ(v.out[0].statement.kind, StatementKind::kShader);
    EXPECT_EQ(v.out[0].statement.shader, "my_filter");
    ASSERT_EQ(v.out[0].statement.params.size(), 1u);
    EXPECT_EQ(v.out[0].statement.params[0].name, "gain");
    ASSERT_EQ(v.out[0].items.size(), 2u);
    EXPECT_EQ(v.out[0].format, nullptr);
    EXPECT_TRUE(validate({shader("", "anything")}).ok);
    // A shader's type list is still a type list.
    EXPECT_NE(error_of({shader("rgbx", "s")}).find("unknown data type \"rgbx\""),
              std::string::npos);
}

TEST(Validate, BareOutputClearsTheListSoFar) {
    Validated v =
        validate({file("", "ct", "a.ct"), shader("rgba", "s"), clear(), file("", "zt", "b.zt")});
    ASSERT_TRUE(v.ok);
    ASSERT_EQ(v.out.size(), 1u);
    EXPECT_EQ(v.out[0].statement.file, "b.zt");
    EXPECT_TRUE(validate({file("", "ct", "a.ct"), clear()}).out.empty());
    // Cleared statements are still checked: the scene is wrong either way.
    EXPECT_FALSE(validate({file("", "nope", "a"), clear()}).ok);
}

fb::Plan plan_of(const std::vector<OutputStatement>& statements) {
    Validated v = validate(statements);
    EXPECT_TRUE(v.ok) << v.diags.format();
    return build_plan(v.out, decls(), fb::FilterDesc{fb::FilterKind::kGauss, 3.0f, 3.0f});
}

TEST(BuildPlan, NothingButRgba) {
    const fb::Plan p = plan_of({});
    EXPECT_TRUE(p.planned(BufferId::kRgba));
    EXPECT_TRUE(p[BufferId::kRgba].modes[1]);
    EXPECT_FALSE(p[BufferId::kRgba].modes[0]);
    EXPECT_EQ(p[BufferId::kRgba].precision, Precision::k8);
    EXPECT_EQ(p[BufferId::kRgba].components, 4);
    for (int b = 1; b < fb::kBufferCount; ++b)
        EXPECT_FALSE(p.planned(static_cast<BufferId>(b)))
            << fb::buffer_name(static_cast<BufferId>(b));
    EXPECT_FALSE(p.lighting);  // nothing reads colour
    EXPECT_EQ(p.filter.kind, fb::FilterKind::kGauss);
    EXPECT_EQ(p.filter.width, 3.0f);
}

TEST(BuildPlan, BuffersModesAndPrecision) {
    const fb::Plan p =
        plan_of({file("", "ct", "a.ct"), file("rgba_16", "ct", "b.ct"), file("-z", "zt", "z1.zt"),
                 file("+z", "zt", "z2.zt"), file("", "tt", "t.tt"), file("", "st", "c.st")});
    EXPECT_EQ(p[BufferId::kRgba].precision, Precision::k16);  // the highest asked
    EXPECT_TRUE(p[BufferId::kRgba].modes[1]);
    EXPECT_FALSE(p[BufferId::kRgba].modes[0]);
    EXPECT_TRUE(p[BufferId::kZ].modes[0]);
    EXPECT_TRUE(p[BufferId::kZ].modes[1]);
    EXPECT_EQ(p[BufferId::kZ].precision, Precision::kFloat);
    EXPECT_EQ(p[BufferId::kZ].components, 1);
    EXPECT_TRUE(p[BufferId::kTag].integer);
    EXPECT_TRUE(p[BufferId::kTag].modes[0]);
    EXPECT_FALSE(p.planned(BufferId::kCoverage));  // st's default is a
    EXPECT_FALSE(p.planned(BufferId::kN));
    EXPECT_TRUE(p.lighting);
}

TEST(BuildPlan, RgbaOnlyInTheModeAsked) {
    const fb::Plan p = plan_of({file("-rgba_fp", "ct", "a.ct")});
    EXPECT_TRUE(p[BufferId::kRgba].modes[0]);
    EXPECT_FALSE(p[BufferId::kRgba].modes[1]);
    EXPECT_EQ(p[BufferId::kRgba].precision, Precision::kFloat);
}

TEST(BuildPlan, UserBuffersAndCoverage) {
    const fb::Plan p = plan_of({file("fb2", "nt", "n.nt"), file("coverage", "st", "c.st")});
    EXPECT_TRUE(p.planned(BufferId::kFb2));
    EXPECT_EQ(p[BufferId::kFb2].components, 3);
    EXPECT_TRUE(p[BufferId::kFb2].modes[0]);
    EXPECT_FALSE(p.planned(BufferId::kFb1));  // declared but not named: not computed
    EXPECT_TRUE(p.planned(BufferId::kCoverage));
    EXPECT_TRUE(p.channels().tag);  // coverage needs labels
    EXPECT_EQ(p.user[2].type, DataTypeId::kN);
    EXPECT_FALSE(p.lighting);
}

struct LightingCase {
    std::vector<OutputStatement> statements;
    bool lighting;
};

TEST(BuildPlan, LightingOnlyWhereColourIsRead) {
    const LightingCase cases[] = {
        {{file("", "zt", "z.zt")}, false},
        {{file("", "st", "a.st")}, false},
        {{file("s_16", "st", "a.st")}, false},  // s is alpha, not a luma of the colour
        {{file("", "vt", "v.vt")}, false},
        {{file("", "bit", "m.bit")}, false},
        {{file("", "nt", "n.nt"), file("", "mt", "m.mt")}, false},
        {{file("fb4", "st", "u.st")}, false},  // content: the material's fb4 constant
        {{file("fb2", "nt", "u.nt")}, false},  // content: Ng
        {{file("", "ct", "c.ct")}, true},
        {{file("", "ht", "h.ht")}, true},
        {{file("", "wt", "w.wt")}, true},     // vts reads intensity
        {{file("fb1", "ct", "d.ct")}, true},  // content: diffuse lighting
        {{file("", "zt", "z.zt"), shader("-z", "s")}, true},
        {{file("", "null", "x")}, true},  // null's default type is rgba
        {{file("z", "null", "x")}, false},
    };
    for (const LightingCase& c : cases) {
        std::string names;
        for (const OutputStatement& s : c.statements) {
            names += s.format;
            names += ':';
            names += s.type_text;
            names += ' ';
        }
        EXPECT_EQ(plan_of(c.statements).lighting, c.lighting) << names;
    }
}

TEST(BuildPlan, PrecisionOfVectorsAndRgbe) {
    EXPECT_EQ(plan_of({file("", "vt", "v.vt")})[BufferId::kRgba].precision, Precision::k16);
    EXPECT_EQ(plan_of({file("", "ht", "h.ht")})[BufferId::kRgba].precision, Precision::kFloat);
    EXPECT_EQ(
        plan_of({file("", "st", "a.st"), file("a_fp", "st", "b.st")})[BufferId::kRgba].precision,
        Precision::kFloat);
}

Validated validate_sized(const std::vector<OutputStatement>& statements, int w, int h) {
    Validated v;
    v.ok = validate_statements(statements, decls(), w, h, v.diags, v.out);
    return v;
}

TEST(Validate, SizesAFormatCannotHoldAreErrorsBeforeRendering) {
    Validated wide = validate_sized({file("", "ct", "a.ct"), file("", "tga", "b.tga"),
                                     file("", "jpg", "c.jpg"), file("", "exr", "d.exr")},
                                    70000, 10);
    EXPECT_FALSE(wide.ok);
    EXPECT_EQ(wide.diags.error_count(), 3) << wide.diags.format();
    EXPECT_TRUE(
        wide.diags.contains("\"ct\" cannot hold a 70000x10 image (at most 65535 pixels a side)"))
        << wide.diags.format();
    EXPECT_TRUE(wide.diags.contains("\"tga\" cannot hold a 70000x10 image"));
    EXPECT_TRUE(wide.diags.contains("\"jpg\" cannot hold a 70000x10 image (at most 65500"));
    // The largest size a 16-bit header holds is fine.
    EXPECT_TRUE(validate_sized({file("", "ct", "a.ct"), file("", "st", "b.st")}, 65535, 1).ok);
    // A size limit beyond the header fields: BMP's 32-bit file size.
    Validated big = validate_sized({file("", "bmp", "a.bmp")}, 40000, 40000);
    EXPECT_FALSE(big.ok);
    EXPECT_TRUE(
        big.diags.contains("\"bmp\" cannot hold a 40000x40000 image: its 32-bit "
                           "file-size field limits a 24-bit file to 4 GiB"))
        << big.diags.format();
}

TEST(Validate, ExrTakesATypeListWithDistinctChannels) {
    Validated v = validate({file("+rgba,-z,n,m,tag,coverage,fb1,fb2,fb4", "exr", "all.exr")});
    ASSERT_TRUE(v.ok) << v.diags.format();
    ASSERT_EQ(v.out.size(), 1u);
    EXPECT_EQ(v.out[0].items.size(), 9u);
    ASSERT_EQ(v.out[0].contents.size(), 9u);
    EXPECT_EQ(v.out[0].contents[6], fb::UserContent::kDiffuse);
    EXPECT_EQ(v.out[0].contents[7], fb::UserContent::kNg);
    EXPECT_EQ(v.out[0].contents[0], fb::UserContent::kMaterial);
    EXPECT_EQ(error_of({file("+z,-z", "exr", "z.exr")}),
              "a.mi:3:12: error: items \"+z\" and \"-z\" would both write channel \"Z\" of the "
              "\"exr\" file\n");
    EXPECT_EQ(error_of({file("rgba,a", "exr", "z.exr")}),
              "a.mi:3:12: error: items \"rgba\" and \"a\" would both write channel \"A\" of the "
              "\"exr\" file\n");
    EXPECT_EQ(error_of({file("z,vta", "exr", "z.exr")}),
              "a.mi:3:5: error: \"exr\" does not accept type \"vta\" (accepted: rgba_h, rgba_fp, "
              "rgba, rgba_16, rgb_h, rgb_fp, rgb, rgb_16, rgbe, a, a_16, a_fp, z, n, m, tag, "
              "coverage, crypto_object, crypto_material, crypto_label, deep)\n");
}

// s, s_16, s_fp are a, a_16, a_fp (the seed's synonyms): accepted by every format that accepts
// the type they stand for, refused by the others, and writing the same channels.
TEST(Validate, AlphaSynonymsGoWhereAlphaGoes) {
    const std::vector<std::pair<std::string, std::string>> synonyms = {
        {"s", "a"}, {"s_16", "a_16"}, {"s_fp", "a_fp"}};
    int accepted = 0;
    for (const FormatDesc& f : formats())
        for (const auto& [s, a] : synonyms) {
            const std::string name = std::string(f.keyword) + " " + s;
            EXPECT_EQ(validate({file(s, std::string(f.keyword), "x")}).ok,
                      validate({file(a, std::string(f.keyword), "x")}).ok)
                << name;
            accepted += validate({file(s, std::string(f.keyword), "x")}).ok ? 1 : 0;
        }
    EXPECT_EQ(accepted, 3 * 4);  // st, map, null, exr
    EXPECT_EQ(error_of({file("rgba,s", "exr", "x.exr")}),
              "a.mi:3:12: error: items \"rgba\" and \"s\" would both write channel \"A\" of the "
              "\"exr\" file\n");
    EXPECT_EQ(error_of({file("s", "ct", "x.ct")}),
              "a.mi:3:5: error: \"ct\" does not accept type \"s\" (accepted: rgba, rgba_16, "
              "rgba_fp, rgbe)\n");
}

// Maya IFF holds one colour item and, beside it, at most one depth (a ZBUF chunk).
TEST(Validate, IffTakesColourAndOneDepth) {
    for (const char* list : {"+rgba,z", "z,rgb", "rgba_16,-z", "rgbe,+z", "rgb_16"}) {
        Validated v = validate({file(list, "iff", "x.iff")});
        EXPECT_TRUE(v.ok) << list << ": " << v.diags.format();
    }
    EXPECT_EQ(error_of({file("z", "iff", "x.iff")}),
              "a.mi:3:5: error: \"iff\" does not accept type \"z\" (accepted: rgb, rgba, rgb_16, "
              "rgba_16, rgbe; z beside one of them)\n");
    EXPECT_EQ(error_of({file("rgba,rgb,z", "iff", "x.iff")}),
              "a.mi:3:12: error: format \"iff\" holds exactly one of rgb, rgba, rgb_16, rgba_16 or "
              "rgbe and at most one z in a file, but \"rgba,rgb,z\" names 2 of the former and 1 of "
              "the latter\n");
    EXPECT_EQ(error_of({file("rgba,+z,-z", "iff", "x.iff")}),
              "a.mi:3:12: error: format \"iff\" holds exactly one of rgb, rgba, rgb_16, rgba_16 or "
              "rgbe and at most one z in a file, but \"rgba,+z,-z\" names 1 of the former and 2 of "
              "the latter\n");
    EXPECT_EQ(error_of({file("rgba,n", "iff", "x.iff")}),
              "a.mi:3:5: error: \"iff\" does not accept type \"n\" (accepted: rgb, rgba, rgb_16, "
              "rgba_16, rgbe; z beside one of them)\n");
    // Formats that hold one type name the ones that hold several, from the registry.
    std::string several;
    for (const FormatDesc& f : formats())
        if (f.multi_type) several += (several.empty() ? "" : ", ") + std::string(f.keyword);
    EXPECT_EQ(several, "iff, exr");
    EXPECT_EQ(error_of({file("rgba,rgbe", "tga", "x.tga")}),
              "a.mi:3:12: error: format \"tga\" writes one type per file, but \"rgba,rgbe\" "
              "names 2 (formats that hold several: " +
                  several + ")\n");
}

TEST(Validate, QualityAndCompressAreCheckedAgainstTheFormat) {
    OutputStatement jpg = file("", "jpg", "a.jpg");
    jpg.quality = 0;
    EXPECT_EQ(error_of({jpg}), "a.mi:3:5: error: quality must be 1 to 100, not 0\n");
    jpg.quality = 75;
    EXPECT_TRUE(validate({jpg}).ok);
    OutputStatement exr = file("z", "exr", "a.exr");
    exr.compress = "piz";
    EXPECT_TRUE(validate({exr}).ok);
    exr.compress = "lzw";
    EXPECT_EQ(error_of({exr}),
              "a.mi:3:5: error: \"exr\" does not know compression \"lzw\" (known: piz, zip, "
              "none, rle, zips, pxr24, b44, b44a, dwaa, dwab)\n");
    // Settings a format has no use for are warned about, not refused.
    OutputStatement ct = file("", "ct", "a.ct");
    ct.quality = 90;
    ct.compress = "rle";
    Validated v = validate({ct});
    EXPECT_TRUE(v.ok);
    EXPECT_EQ(v.diags.warning_count(), 2) << v.diags.format();
}

}  // namespace
}  // namespace fbtrace::output
