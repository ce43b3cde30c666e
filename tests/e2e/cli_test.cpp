// End-to-end tests of build/fbtrace: exit codes, located errors, the demo's files, and
// byte-identical output whatever the thread count.
#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include "output/formats/format.h"
#include "renderer/mi/parser.h"
#include "tests/support/test_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;

std::string fbtrace_cmd(const std::string& args) {
    return test::shell_quote((test::binary_dir() / "fbtrace").string()) + " " + args;
}

fs::path bad(const std::string& name) {
    return test::source_dir() / "tests/renderer/mi/bad" / name;
}
fs::path demo() {
    return test::source_dir() / "scenes/demo.mi";
}

// Every file output statement of a scene (parsed with the real parser).
std::vector<std::string> output_files(const fs::path& scene) {
    Diagnostics diags;
    auto desc = mi::parse_scene_file(scene, {}, diags);
    EXPECT_TRUE(desc) << diags.format();
    std::vector<std::string> files;
    if (!desc) return files;
    for (const auto& cam : desc->cameras)
        for (const auto& st : cam.outputs)
            if (st.kind == output::StatementKind::kFile && st.format != "null")
                files.push_back(st.file);
    return files;
}

TEST(Cli, MalformedScenesExitTwoWithLocatedErrorsAndWriteNothing) {
    const std::vector<std::string> files = {"number-expected.mi",
                                            "missing-end.mi",
                                            "missing-end-at-eof.mi",
                                            "undefined-material.mi",
                                            "undefined-object.mi",
                                            "undefined-instance.mi",
                                            "undefined-polygon-material.mi",
                                            "cycle-a.mi",
                                            "missing-obj.mi",
                                            "obj-nan.mi",
                                            "obj-range.mi",
                                            "obj-zero.mi",
                                            "polygon-two-vertices.mi",
                                            "resolution-zero.mi",
                                            "resolution-negative.mi",
                                            "render-camera-not-instance.mi",
                                            "unterminated-string.mi",
                                            "light-not-instance.mi",
                                            "bad-options.mi",
                                            "bad-shader-params.mi",
                                            "trilist-count.mi",
                                            "several-errors.mi"};
    const std::regex located(R"((^|\n)[^\n:]+\.(mi|obj):[0-9]+:[0-9]+: error: )");
    for (const std::string& f : files) {
        test::TempDir out;
        const auto r = test::run(fbtrace_cmd(test::shell_quote(bad(f).string()) + " --outdir " +
                                             test::shell_quote(out.path().string())));
        EXPECT_EQ(r.exit_code, 2) << f << "\n" << r.err;
        EXPECT_TRUE(std::regex_search(r.err, located)) << f << ": " << r.err;
        EXPECT_TRUE(fs::is_empty(out.path())) << f;
    }
}

TEST(Cli, UnknownFormatAndRejectedTypeAreReportedBeforeRendering) {
    test::TempDir dir;
    test::write_text(dir / "s.mi",
                     "options \"o\" end options\n"
                     "camera \"c\"\n"
                     "  output \"+rgba\" \"ct\" \"ok.ct\"\n"
                     "  output \"z\" \"nosuch\" \"a.x\"\n"
                     "  output \"rgba\" \"zt\" \"b.zt\"\n"
                     "  resolution 8 8\n"
                     "end camera\n"
                     "instance \"ci\" \"c\" end instance\n"
                     "instgroup \"r\" \"ci\" end instgroup\n"
                     "render \"r\" \"ci\" \"o\"\n");
    const auto r = test::run(fbtrace_cmd(test::shell_quote((dir / "s.mi").string()) + " --outdir " +
                                         test::shell_quote(dir.path().string())));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("s.mi:4:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("unknown format \"nosuch\""), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("s.mi:5:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("\"zt\" does not accept type \"rgba\" (accepted: z)"), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "ok.ct"));  // validation comes before rendering
}

TEST(Cli, FormatsThatCannotHoldTheImageAreRefusedBeforeRendering) {
    test::TempDir dir;
    test::write_text(dir / "s.mi",
                     "options \"o\" samples 0 0 end options\n"
                     "camera \"c\"\n"
                     "  output \"+rgba\" \"ct\" \"a.ct\"\n"
                     "  output \"rgb\" \"qntpal\" \"a.yuv\"\n"
                     "  output \"rgb\" \"picture\" \"a.picture\"\n"
                     "  resolution 64 48\n"
                     "end camera\n"
                     "instance \"ci\" \"c\" end instance\n"
                     "instgroup \"r\" \"ci\" end instgroup\n"
                     "render \"r\" \"ci\" \"o\"\n");
    const auto r = test::run(fbtrace_cmd(test::shell_quote((dir / "s.mi").string()) + " --outdir " +
                                         test::shell_quote(dir.path().string())));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("s.mi:4:3: error: cannot write a 64 x 48 image as \"qntpal\""),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("s.mi:5:3: error: format \"picture\" (CATIA PICTURE) cannot be written"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "a.ct"));
}

TEST(Cli, UsageErrorsExitTwo) {
    for (const std::string& args :
         {std::string(""), std::string("--no-such-option x.mi"), std::string("x.mi --threads 0"),
          std::string("x.mi --samples 2 1"), std::string("x.mi --resolution 0 5"),
          std::string("x.mi --filter blurry 1 1"), std::string("a.mi b.mi")}) {
        const auto r = test::run(fbtrace_cmd(args));
        EXPECT_EQ(r.exit_code, 2) << args;
        EXPECT_NE(r.err.find("error:"), std::string::npos) << args;
    }
    const auto missing = test::run(fbtrace_cmd("/no/such/scene.mi"));
    EXPECT_EQ(missing.exit_code, 2);
    EXPECT_NE(missing.err.find("/no/such/scene.mi"), std::string::npos) << missing.err;
}

TEST(Cli, InformationalCommands) {
    auto r = test::run(fbtrace_cmd("--version"));
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("fbtrace "), std::string::npos);
    r = test::run(fbtrace_cmd("--help"));
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("--outdir"), std::string::npos);
    r = test::run(fbtrace_cmd("--list-formats"));
    EXPECT_EQ(r.exit_code, 0);
    for (const auto& f : output::formats())
        EXPECT_NE(r.out.find(std::string(f.keyword)), std::string::npos) << f.keyword;
    r = test::run(fbtrace_cmd("--list-types"));
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("rgba_16"), std::string::npos);
    // s keeps its keyword, as the seed's synonym of a.
    EXPECT_NE(r.out.find("\ns_16           1    16  rgba    the same as a_16\n"), std::string::npos)
        << r.out;
    // The Cryptomatte types, beyond mental ray's table.
    EXPECT_NE(r.out.find("\ncrypto_material 2 x ranks  32  exr only"), std::string::npos) << r.out;
    // The user buffer contents, the compositors' raster motion among them.
    for (const char* content : {"\nalbedo ", "\nraster_motion ", "\nblender_vector "})
        EXPECT_NE(r.out.find(content), std::string::npos) << content << "\n" << r.out;
}

TEST(Cli, ReadmeFormatTableMatchesTheRegistry) {
    const auto r = test::run(fbtrace_cmd("--list-formats"));
    ASSERT_EQ(r.exit_code, 0);
    const std::string readme = test::read_text(test::source_dir() / "README.md");
    const std::string block = "<!-- formats:begin -->\n```\n" + r.out + "```\n<!-- formats:end -->";
    EXPECT_NE(readme.find(block), std::string::npos)
        << "README.md's format table is stale: run tools/readme-formats";
}

TEST(Cli, DocsFormatTableMatchesTheRegistry) {
    const auto r = test::run(fbtrace_cmd("--list-formats"));
    ASSERT_EQ(r.exit_code, 0);
    const std::string docs = test::read_text(test::source_dir() / "docs/formats.md");
    const std::string block = "<!-- formats:begin -->\n```\n" + r.out + "```\n<!-- formats:end -->";
    EXPECT_NE(docs.find(block), std::string::npos)
        << "docs/formats.md's format table is stale: run tools/readme-formats";
}

TEST(Cli, DemoWritesEveryFileItNames) {
    const auto files = output_files(demo());
    ASSERT_GE(files.size(), 10u);
    test::TempDir out;
    const auto r = test::run(fbtrace_cmd(test::shell_quote(demo().string()) +
                                         " --quiet --resolution 96 64 --outdir " +
                                         test::shell_quote(out.path().string())));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const std::string& f : files) {
        const fs::path p = out / f;
        ASSERT_TRUE(fs::exists(p)) << f;
        const auto bytes = test::read_bytes(p);
        const output::FormatDesc* fmt = output::detect_format(bytes, p.string());
        ASSERT_NE(fmt, nullptr) << f;
        ASSERT_NE(fmt->read, nullptr) << f;
        std::string error;
        const auto image = fmt->read(bytes, p.string(), error);
        ASSERT_TRUE(image) << f << ": " << error;
        EXPECT_EQ(image->width, 96) << f;
        EXPECT_EQ(image->height, 64) << f;
    }
    // Nothing but the named files: no temporary files left behind.
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(out.path())) {
        (void)e;
        ++n;
    }
    EXPECT_EQ(n, files.size());
}

TEST(Cli, OneAndTwoThreadsWriteIdenticalBytes) {
    test::TempDir a, b;
    const std::string common = test::shell_quote(demo().string()) + " --quiet --resolution 150 100";
    const auto ra = test::run(
        fbtrace_cmd(common + " --threads 1 --outdir " + test::shell_quote(a.path().string())));
    const auto rb = test::run(
        fbtrace_cmd(common + " --threads 2 --outdir " + test::shell_quote(b.path().string())));
    ASSERT_EQ(ra.exit_code, 0) << ra.err;
    ASSERT_EQ(rb.exit_code, 0) << rb.err;
    for (const std::string& f : output_files(demo()))
        EXPECT_EQ(test::read_bytes(a / f), test::read_bytes(b / f)) << f;
}

TEST(Cli, LabelsSurviveIntoTheTagFileExactly) {
    // Two squares with labels above 2^24, written to a tt file and read back.
    test::TempDir dir;
    std::string scene =
        "options \"o\" samples 0 0 end options\n"
        "camera \"c\" output \"tag\" \"tt\" \"l.tt\" output \"fb0\" \"tt\" \"i.tt\"\n"
        "  focal 1 aperture 1 aspect 2 resolution 8 4 end camera\n"
        "instance \"ci\" \"c\" end instance\n";
    const char* tags[2] = {"4294967295", "16777217"};
    for (int k = 0; k < 2; ++k) {
        const std::string x0 = k == 0 ? "-5" : "0", x1 = k == 0 ? "0" : "5";
        scene += "object \"o" + std::to_string(k) + "\" tag " + tags[k] + " group " + x0 +
                 " -5 -2 " + x1 + " -5 -2 " + x1 + " 5 -2 " + x0 +
                 " 5 -2 v 0 v 1 v 2 v 3 c 0 1 2 3 end group end object\n"
                 "instance \"i" +
                 std::to_string(k) + "\" \"o" + std::to_string(k) + "\" end instance\n";
    }
    scene = scene.replace(scene.find("options \"o\""), 11,
                          "options \"o\" frame buffer 0 \"-tag\" \"fb0 content\" \"instance\"");
    scene += "instgroup \"r\" \"ci\" \"i0\" \"i1\" end instgroup render \"r\" \"ci\" \"o\"\n";
    test::write_text(dir / "s.mi", scene);
    const auto r =
        test::run(fbtrace_cmd(test::shell_quote((dir / "s.mi").string()) + " --quiet --outdir " +
                              test::shell_quote(dir.path().string())));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : {"l.tt", "i.tt"}) {
        const auto bytes = test::read_bytes(dir / f);
        const output::FormatDesc* tt = output::find_format("tt");
        std::string error;
        const auto image = tt->read(bytes, (dir / f).string(), error);
        ASSERT_TRUE(image) << error;
        const bool labels = std::string(f) == "l.tt";
        EXPECT_EQ(image->uint_at(1, 2, 0), labels ? 4294967295u : 1u)
            << f;  // left half: placed object 1
        EXPECT_EQ(image->uint_at(6, 1, 0), labels ? 16777217u : 2u) << f;  // right half: object 2
    }
}

TEST(Cli, AMissingOutputFolderIsCreatedBeforeRendering) {
    test::TempDir dir;
    const fs::path out = dir / "missing" / "deeper";
    const auto r = test::run(fbtrace_cmd(test::shell_quote(demo().string()) +
                                         " --quiet --resolution 16 16 --outdir " +
                                         test::shell_quote(out.string())));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(out / "beauty.ct")) << r.err;
}

TEST(Cli, AnOutputFolderThatCannotBeMadeIsAnErrorBeforeRendering) {
    test::TempDir dir;
    test::write_text(dir / "file", "a file, not a folder");
    const auto r =
        test::run(fbtrace_cmd(test::shell_quote(demo().string()) + " --resolution 16 16 --outdir " +
                              test::shell_quote((dir / "file" / "sub").string())));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("error: --outdir: cannot create folder"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("samples/pixel"), std::string::npos) << r.err;  // nothing rendered
    EXPECT_NE(r.err.find("nothing rendered (exit 2)"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace fbtrace
