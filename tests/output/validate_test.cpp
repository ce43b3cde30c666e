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
    v.ok = validate_statements(statements, decls(), v.diags, v.out);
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
              "iff, picture, qntpal, qntntsc, ct, st, vt, wt, zt, nt, mt, tt, bit, ht, null)\n");
    EXPECT_EQ(error_of({file("rgba", "zt", "f.zt")}),
              "a.mi:3:5: error: \"zt\" does not accept type \"rgba\" (accepted: z)\n");
    EXPECT_EQ(error_of({file("rgb", "ct", "f.ct")}),
              "a.mi:3:5: error: \"ct\" does not accept type \"rgb\" (accepted: rgba, rgba_16, "
              "rgba_fp)\n");
    EXPECT_EQ(error_of({file("fb1", "zt", "f.zt")}),
              "a.mi:3:5: error: \"zt\" does not accept type \"rgba_fp\" of fb1 (accepted: z)\n");
    EXPECT_EQ(error_of({file("rgba,rgba_16", "ct", "f.ct")}),
              "a.mi:3:12: error: format \"ct\" writes one type per file, but \"rgba,rgba_16\" "
              "names 2\n");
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

}  // namespace
}  // namespace fbtrace::output
