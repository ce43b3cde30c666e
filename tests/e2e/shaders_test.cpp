// End-to-end tests of output statements and output shaders through build/fbtrace: the
// manual's filter example, a C shader library linked at run time, refusals, --safe and
// --strict, validation, and failures that must not damage other statements' files.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "output/formats/format.h"
#include "tests/e2e/e2e_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;

fs::path shader_dir() {
    return test::binary_dir() / "tests/shaders";
}

std::string fbtrace_cmd(const std::string& args, const std::string& env = "") {
    std::string cmd = env;
    if (!cmd.empty()) cmd += ' ';
    cmd += test::shell_quote((test::binary_dir() / "fbtrace").string());
    cmd += ' ';
    cmd += args;
    return cmd;
}

using test::read_image;
using test::render;

// No temporary file may be left in `dir`.
void expect_no_temporaries(const fs::path& dir) {
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

using test::plane_scene;

const char* kTint =
    "  output \"rgba_fp\" \"ct\" \"plain.ct\"\n"
    "  output \"fb1\" \"depth_tint\" ( \"near\" 2, \"far\" 8, \"color\" 0 0.3 1 )\n"
    "  output \"rgba_fp\" \"ct\" \"tinted.ct\"\n"
    "  output \"fb1\" \"ct\" \"ids.ct\"\n";

TEST(OutputShaders, TheManualsFilterExampleWritesFilesThatDifferExactlyByTheFilter) {
    test::TempDir out;
    const auto r =
        render(test::source_dir() / "scenes/shaders/filter.mi", out.path(), "--resolution 60 40");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fb::TypedImage a = read_image(out / "unfiltered.ct");
    const fb::TypedImage b = read_image(out / "filtered.ct");
    ASSERT_EQ(a.type, fb::DataTypeId::kRgbaFp);
    ASSERT_EQ(a.width, 60);
    ASSERT_EQ(b.width, 60);
    bool differs = false;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            for (int c = 0; c < 4; ++c) {
                double s = 0;  // the 3×3 box, clamped at the borders
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx)
                        s += a.float_at(std::clamp(x + dx, 0, a.width - 1),
                                        std::clamp(y + dy, 0, a.height - 1), c);
                ASSERT_NEAR(b.float_at(x, y, c), s / 9, 2e-6) << x << "," << y << "," << c;
                differs = differs || a.float_at(x, y, c) != b.float_at(x, y, c);
            }
    EXPECT_TRUE(differs);
}

TEST(OutputShaders, ACShaderLibraryReadsZAndTagAndWritesRgbaAndAUserBuffer) {
    for (const bool via_path : {true, false}) {
        test::TempDir dir;
        std::string env;
        std::string link = "link \"depth_tint.so\"\n";
        if (via_path) {
            env = "FBTRACE_SHADER_PATH=" + test::shell_quote(shader_dir().string());
        } else {  // relative to the scene's folder
            fs::copy_file(shader_dir() / "depth_tint.so", dir / "depth_tint.so");
            link = "link \"./depth_tint.so\"\n";
        }
        test::write_text(dir / "s.mi", plane_scene(kTint, link));
        const auto r = render(dir / "s.mi", dir.path(), "", env);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const fb::TypedImage plain = read_image(dir / "plain.ct");
        const fb::TypedImage tinted = read_image(dir / "tinted.ct");
        const fb::TypedImage ids = read_image(dir / "ids.ct");
        // Depth 5 between near 2 and far 8: half way to the tint (0, 0.3, 1) times alpha 1.
        const float tint[3] = {0.0f, 0.3f, 1.0f};
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(tinted.float_at(5, 5, c), 0.5 * plain.float_at(5, 5, c) + 0.5 * tint[c],
                        1e-5);
        EXPECT_EQ(ids.float_at(5, 5, 0), 7.0f);          // the label
        EXPECT_NEAR(ids.float_at(5, 5, 1), 5.0f, 1e-5);  // the depth
    }
}

TEST(OutputShaders, ALibraryBuiltForAnotherAbiIsRefusedNamingBothVersions) {
    test::TempDir dir;
    test::write_text(dir / "s.mi", plane_scene(kTint, "link \"depth_tint_abi99.so\"\n"));
    const auto r = render(dir / "s.mi", dir.path(), "",
                          "FBTRACE_SHADER_PATH=" + test::shell_quote(shader_dir().string()));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("s.mi:1:1: error: shader library"), std::string::npos) << r.err;
    EXPECT_NE(
        r.err.find("depth_tint_abi99.so\" was built for fbtrace shader ABI version 99, but this "
                   "fbtrace has version 1"),
        std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "plain.ct"));
}

TEST(OutputShaders, ForeignAndMissingLibrariesWarnAndStrictMakesThemErrors) {
    for (const std::string lib : {"not_a_shader.so", "no_such_library.so"}) {
        test::TempDir dir;
        test::write_text(dir / "s.mi", plane_scene("  output \"+rgba\" \"ct\" \"a.ct\"\n",
                                                   "link \"" + lib + "\"\n"));
        const std::string env = "FBTRACE_SHADER_PATH=" + test::shell_quote(shader_dir().string());
        const auto r = render(dir / "s.mi", dir.path(), "", env);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        EXPECT_NE(r.err.find("s.mi:1:1: warning:"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(lib == "not_a_shader.so" ? "is not an fbtrace shader library"
                                                      : "cannot find shader library"),
                  std::string::npos)
            << r.err;
        EXPECT_TRUE(fs::exists(dir / "a.ct"));
        const auto strict = render(dir / "s.mi", dir.path(), "--strict", env);
        EXPECT_EQ(strict.exit_code, 2) << strict.err;
        EXPECT_NE(strict.err.find("s.mi:1:1: error:"), std::string::npos) << strict.err;
    }
}

TEST(OutputShaders, SafeLoadsNoLibraryAndUnknownShadersAreSkipped) {
    test::TempDir dir;
    test::write_text(dir / "s.mi", plane_scene(kTint, "link \"depth_tint.so\"\n"));
    const std::string env = "FBTRACE_SHADER_PATH=" + test::shell_quote(shader_dir().string());
    const auto r = render(dir / "s.mi", dir.path(), "--safe", env);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("--safe: library \"depth_tint.so\" is not loaded"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("unknown output shader \"depth_tint\"; the statement is skipped"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(test::read_bytes(dir / "plain.ct"), test::read_bytes(dir / "tinted.ct"));
    const auto strict = render(dir / "s.mi", dir.path(), "--safe --strict", env);
    EXPECT_EQ(strict.exit_code, 2) << strict.err;
}

TEST(OutputShaders, StrictTurnsAnUnknownShaderIntoExitTwo) {
    test::TempDir dir;
    test::write_text(dir / "s.mi",
                     plane_scene("  output \"+rgba\" \"mayaShaderGlow\" ( \"glow\" 1 )\n"
                                 "  output \"+rgba\" \"ct\" \"a.ct\"\n"));
    auto r = render(dir / "s.mi", dir.path());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("s.mi:9:3: warning: unknown output shader \"mayaShaderGlow\""),
              std::string::npos)
        << r.err;
    r = render(dir / "s.mi", dir.path(), "--strict");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("s.mi:9:3: error: unknown output shader"), std::string::npos) << r.err;
}

TEST(OutputShaders, EveryValidationErrorIsReportedTogetherBeforeRendering) {
    test::TempDir dir;
    test::write_text(dir / "s.mi",
                     plane_scene("  output \"+rgba\" \"ct\" \"first.ct\"\n"
                                 "  output \"+rgba\" \"depth_fade\" ( \"tfar\" \"far away\" )\n"
                                 "  output \"+rgba\" \"depth_fade\" ( \"tmid\" 3 )\n"
                                 "  output \"+rgba\" \"contour\" ( \"color\" 1 0 )\n"
                                 "  output \"fb5\" \"ct\" \"fb5.ct\"\n"
                                 "  output \"z\" \"nosuch\" \"z.x\"\n"
                                 "  output \"rgba\" \"zt\" \"z.zt\"\n"));
    const auto r = render(dir / "s.mi", dir.path());
    EXPECT_EQ(r.exit_code, 2);
    for (const char* m :
         {"parameter \"tfar\" of output shader \"depth_fade\" takes a number",
          "output shader \"depth_fade\" has no parameter \"tmid\" (parameters: tnear, tfar)",
          "parameter \"color\" of output shader \"contour\" takes a color", "fb5",
          "unknown format \"nosuch\"", "\"zt\" does not accept type \"rgba\" (accepted: z)"})
        EXPECT_NE(r.err.find(m), std::string::npos) << m << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "first.ct"));
}

TEST(OutputShaders, OutputOffSkipsShaders) {
    test::TempDir dir;
    test::write_text(dir / "s.mi",
                     plane_scene("  output \"rgba_fp\" \"ct\" \"plain.ct\"\n"
                                 "  output \"+rgba\" \"exposure_gamma\" ( \"exposure\" 2 )\n"
                                 "  output \"rgba_fp\" \"ct\" \"after.ct\"\n",
                                 "", "  output off\n"));
    const auto r = render(dir / "s.mi", dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(test::read_bytes(dir / "plain.ct"), test::read_bytes(dir / "after.ct"));
}

// Failures: each statement that fails is reported at its line, exits 1, leaves no temporary
// file, and does not touch the files of the statements before and after it.
TEST(OutputShaders, AShaderErrorFailsOnlyItsStatement) {
    test::TempDir dir;
    test::write_text(dir / "s.mi",
                     plane_scene("  output \"+rgba\" \"ct\" \"before.ct\"\n"
                                 "  output \"+rgba\" \"depth_fade\" ( \"tnear\" 5, \"tfar\" 5 )\n"
                                 "  output \"+rgba\" \"ct\" \"after.ct\"\n"));
    const auto r = render(dir / "s.mi", dir.path());
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(
        r.err.find(
            "s.mi:10:3: error: output shader \"depth_fade\": tfar must be greater than tnear"),
        std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("s.mi:10:3: error: output shader \"depth_fade\" (built-in) failed"),
              std::string::npos)
        << r.err;
    EXPECT_TRUE(fs::exists(dir / "before.ct"));
    EXPECT_TRUE(fs::exists(dir / "after.ct"));
    expect_no_temporaries(dir.path());
}

TEST(OutputShaders, AFileThatCannotBeReplacedFailsOnlyItsStatement) {
    test::TempDir dir;
    // A missing folder is created before rendering; a target that is a folder fails when the
    // file is renamed into place, and only that statement fails.
    fs::create_directory(dir / "taken.ct");
    test::write_text(dir / "s.mi", plane_scene("  output \"+rgba\" \"ct\" \"before.ct\"\n"
                                               "  output \"+rgba\" \"ct\" \"missing/folder/x.ct\"\n"
                                               "  output \"+rgba\" \"ct\" \"taken.ct\"\n"
                                               "  output \"+rgba\" \"ct\" \"after.ct\"\n"));
    test::write_text(dir / "before.ct", "an earlier render");
    const auto r = render(dir / "s.mi", dir.path());
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_TRUE(fs::exists(dir / "missing/folder/x.ct")) << r.err;
    EXPECT_NE(r.err.find("s.mi:11:3: error:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("taken.ct"), std::string::npos) << r.err;
    EXPECT_NE(test::read_text(dir / "before.ct"), "an earlier render");  // rewritten, whole
    EXPECT_TRUE(fs::is_directory(dir / "taken.ct"));
    EXPECT_TRUE(fs::exists(dir / "after.ct"));
    expect_no_temporaries(dir.path());
    expect_no_temporaries(dir / "missing/folder");
}

TEST(OutputShaders, AnUnwritableFolderIsAnErrorBeforeRendering) {
    test::TempDir dir;
    // A folder nobody may write to (for root, /proc refuses): reported with the statement
    // before anything renders, so no other file is touched.
    const std::string blocked =
        geteuid() == 0 ? "/proc/self/blocked.ct" : (dir / "ro/blocked.ct").string();
    if (geteuid() != 0) {
        fs::create_directory(dir / "ro");
        fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    }
    test::write_text(dir / "s.mi", plane_scene("  output \"+rgba\" \"ct\" \"before.ct\"\n"
                                               "  output \"+rgba\" \"ct\" \"" +
                                               blocked + "\"\n"));
    test::write_text(dir / "before.ct", "an earlier render");
    const auto r = render(dir / "s.mi", dir.path());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("s.mi:10:3: error: output \"ct\" \"" + blocked + "\": cannot "),
              std::string::npos)
        << r.err;
    EXPECT_EQ(test::read_text(dir / "before.ct"), "an earlier render");
    expect_no_temporaries(dir.path());
}

TEST(OutputShaders, AFileSizeLimitHitMidWriteLeavesNoPartialFile) {
    test::TempDir dir;
    // 16×12 rgba_fp is 3080 bytes; a 400×300 rgba_fp ct (1.9 MB) exceeds a 512 KB limit.
    test::write_text(dir / "s.mi", plane_scene("  output \"+rgba\" \"ct\" \"small.ct\"\n"
                                               "  output \"rgba_fp\" \"ct\" \"big.ct\"\n"
                                               "  output \"z\" \"zt\" \"small.zt\"\n"));
    test::write_text(dir / "big.ct", "the previous big.ct");
    const auto r =
        test::run("ulimit -f 1024; " + fbtrace_cmd(test::shell_quote((dir / "s.mi").string()) +
                                                   " --quiet --resolution 400 300 --outdir " +
                                                   test::shell_quote(dir.path().string())));
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("s.mi:10:3: error:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("big.ct: cannot write"), std::string::npos) << r.err;
    EXPECT_EQ(test::read_text(dir / "big.ct"), "the previous big.ct");  // untouched
    EXPECT_TRUE(fs::exists(dir / "small.ct"));
    EXPECT_TRUE(fs::exists(dir / "small.zt"));
    expect_no_temporaries(dir.path());
}

TEST(OutputShaders, ListShadersShowsNamesBuffersParametersAndLinkedLibraries) {
    auto r = test::run(fbtrace_cmd("--list-shaders"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* s : {"depth_fade  buffers \"+rgba,-z\"", "glow", "dof", "motion_blur",
                          "motion_vectors", "label_matte", "contour", "filter", "exposure_gamma",
                          "\"labels\" integer array, default [1]"})
        EXPECT_NE(r.out.find(s), std::string::npos) << s;
    test::TempDir dir;
    test::write_text(dir / "s.mi", plane_scene(kTint, "link \"depth_tint.so\"\n"));
    r = test::run(fbtrace_cmd("--list-shaders " + test::shell_quote((dir / "s.mi").string()),
                              "FBTRACE_SHADER_PATH=" + test::shell_quote(shader_dir().string())));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("depth_tint  buffers \"-z,-tag\""), std::string::npos) << r.out;
}

TEST(OutputStatements, NamedShadersBareOutputAndFramebufferBlocks) {
    test::TempDir dir;
    // `= "named"` runs the shader statement's declaration with its parameters; a bare `output`
    // drops the statements before it; a framebuffer block with a filename is written after the
    // output statements.
    std::string scene = plane_scene(
        "  output \"+rgba\" \"ct\" \"dropped.ct\"\n"
        "  output\n"
        "  framebuffer \"main\" datatype \"rgba_fp\" filename \"block.ct\" filetype \"ct\" primary "
        "on\n"
        "  output \"rgba_fp\" \"ct\" \"plain.ct\"\n"
        "  output \"+rgba\" = \"fade\"\n"
        "  output \"rgba_fp\" \"ct\" \"faded.ct\"\n",
        "shader \"fade\" \"depth_fade\" ( \"tnear\" 4, \"tfar\" 6 )\n");
    test::write_text(dir / "s.mi", scene);
    const auto r = render(dir / "s.mi", dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(fs::exists(dir / "dropped.ct"));
    const fb::TypedImage plain = read_image(dir / "plain.ct");
    const fb::TypedImage faded = read_image(dir / "faded.ct");
    const fb::TypedImage block = read_image(dir / "block.ct");
    // Depth 5 is half way from tnear 4 to tfar 6.
    EXPECT_NEAR(faded.float_at(3, 3, 3), 0.5 * plain.float_at(3, 3, 3), 1e-6);
    // The block comes after every statement: it sees the faded colour.
    EXPECT_EQ(block.float_at(3, 3, 3), faded.float_at(3, 3, 3));
}

TEST(OutputShaders, MotionBlurSmearsTheMovingBoxOverTheFloorBesideIt) {
    // scenes/shaders/motion_blur.mi: the green box moves 0.8 along x in front of the floor, about
    // 10 pixels at this size, so its smear reaches some 6 pixels beside it (half the motion and
    // the bilinear splat). Static pixels (m = 0) beside the box change; those 10 or more pixels
    // from every moving pixel keep their bytes.
    test::TempDir out;
    const auto r = render(test::source_dir() / "scenes/shaders/motion_blur.mi", out.path(),
                          "--resolution 96 64");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fb::TypedImage before = read_image(out / "before.ct");
    const fb::TypedImage after = read_image(out / "after.ct");
    const fb::TypedImage motion = read_image(out / "motion.mt");
    ASSERT_EQ(before.width, 96);
    ASSERT_EQ(after.width, 96);
    ASSERT_EQ(motion.width, 96);
    auto moving = [&](int x, int y) {
        for (int c = 0; c < 3; ++c)
            if (motion.float_at(x, y, c) != 0) return true;
        return false;
    };
    std::vector<std::pair<int, int>> movers;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 96; ++x)
            if (moving(x, y)) movers.emplace_back(x, y);
    ASSERT_GT(movers.size(), 20u);
    int smeared = 0, far = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 96; ++x) {
            if (moving(x, y)) continue;
            int distance = 1 << 20;
            for (const auto& [mx, my] : movers)
                distance = std::min(distance, std::max(std::abs(mx - x), std::abs(my - y)));
            bool changed = false;
            for (int c = 0; c < 4; ++c)
                changed = changed || before.float_at(x, y, c) != after.float_at(x, y, c);
            if (distance <= 2 && changed) ++smeared;
            if (distance >= 10) {
                ++far;
                EXPECT_FALSE(changed) << x << "," << y;
            }
        }
    EXPECT_GT(smeared, 10);
    EXPECT_GT(far, 96 * 64 / 2);
}

// SPEC.md §1: a buffer is 8-bit unless a statement asks for more, and shaders see what it
// holds. Colour 2.0 (light 4 on diffuse 0.5) reads 1.0 from an 8-bit buffer, so an exposure of
// -1 gives 0.5; an rgba_fp statement keeps 2.0, which gives 1.0. User buffers follow their own
// declared types the same way.
std::string bright_scene(const std::string& outputs) {
    return "options \"opt\"\n  samples 0 0\n"
           "  frame buffer 2 \"+rgba\"\n  frame buffer 3 \"+rgba_fp\"\nend options\n"
           "light \"l\" \"mib_light_infinite\" ( \"color\" 4 4 4 ) direction 0 0 -1 end light\n"
           "instance \"l_i\" \"l\" end instance\n"
           "material \"m\" \"mib_illum_lambert\" ( \"diffuse\" 0.5 0.5 0.5, \"fb2\" 2 2 2 1, "
           "\"fb3\" 2 2 2 1 ) end material\n"
           "camera \"cam\"\n" +
           outputs +
           "  focal 1 aperture 1 aspect 1 resolution 8 8\nend camera\n"
           "instance \"cam_i\" \"cam\" end instance\n"
           "object \"plane\" group -20 -20 -5  20 -20 -5  20 20 -5  -20 20 -5 "
           "v 0 v 1 v 2 v 3 c 0 1 2 3 end group end object\n"
           "instance \"plane_i\" \"plane\" material \"m\" end instance\n"
           "instgroup \"root\" \"cam_i\" \"l_i\" \"plane_i\" end instgroup\n"
           "render \"root\" \"cam_i\" \"opt\"\n";
}

TEST(OutputShaders, ShadersSeeTheBufferAtItsPrecision) {
    const std::string expose =
        "  output \"+rgba,fb2,fb3\" \"exposure_gamma\" ( \"exposure\" -1 )\n"
        "  output \"rgba\" \"ct\" \"rgba.ct\"\n"
        "  output \"fb2\" \"ct\" \"fb2.ct\"\n"
        "  output \"fb3\" \"ct\" \"fb3.ct\"\n";
    for (const bool fp : {false, true}) {
        test::TempDir dir;
        // An rgba_fp statement anywhere (here a null file) makes the RGBA buffer float.
        const std::string wants_fp = fp ? "  output \"rgba_fp\" \"null\" \"none\"\n" : "";
        test::write_text(dir / "s.mi", bright_scene(wants_fp + expose));
        const auto r = render(dir / "s.mi", dir.path());
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const fb::TypedImage rgba = read_image(dir / "rgba.ct");
        ASSERT_EQ(rgba.type, fb::DataTypeId::kRgba);
        // 8-bit: 2.0 is held as 1.0, halved to 0.5, stored as 128; float: 2.0 halved to 1.0.
        EXPECT_EQ(rgba.uint_at(4, 4, 0), fp ? 255u : 128u) << "fp " << fp;
        EXPECT_EQ(rgba.uint_at(4, 4, 3), 255u);
        const fb::TypedImage fb2 = read_image(dir / "fb2.ct");
        ASSERT_EQ(fb2.type, fb::DataTypeId::kRgba);
        EXPECT_EQ(fb2.uint_at(4, 4, 0), 128u);  // declared rgba: 8-bit whatever rgba is
        const fb::TypedImage fb3 = read_image(dir / "fb3.ct");
        ASSERT_EQ(fb3.type, fb::DataTypeId::kRgbaFp);
        EXPECT_FLOAT_EQ(fb3.float_at(4, 4, 0), 1.0f);  // declared rgba_fp: 2.0 halved
    }
}

TEST(OutputShaders, WhatAShaderWritesIsHeldAtTheBuffersPrecision) {
    // An 8-bit buffer clamps what a shader leaves: exposure +1 then -1 gives back at most 1.0,
    // halved to 0.5; in a float buffer the first doubling is kept, so colour 1 comes back.
    for (const bool fp : {false, true}) {
        test::TempDir dir;
        const std::string wants_fp = fp ? "  output \"rgba_fp\" \"null\" \"none\"\n" : "";
        test::write_text(dir / "s.mi",
                         bright_scene(wants_fp + "  output \"exposure_gamma\" ( \"exposure\" -1 )\n"
                                                 "  output \"exposure_gamma\" ( \"exposure\" -1 )\n"
                                                 "  output \"exposure_gamma\" ( \"exposure\" 1 )\n"
                                                 "  output \"rgba\" \"ct\" \"rgba.ct\"\n"));
        const auto r = render(dir / "s.mi", dir.path());
        ASSERT_EQ(r.exit_code, 0) << r.err;
        // 8-bit: 2 -> 1 (held) -> 0.5 -> 0.25 (64/255 held) -> 128/255; float: 2 -> 1 -> 0.5 -> 1.
        EXPECT_EQ(read_image(dir / "rgba.ct").uint_at(4, 4, 0), fp ? 255u : 128u) << "fp " << fp;
    }
}

TEST(OutputShaders, EveryBuiltinHasAScene) {
    for (const char* name : {"depth_fade", "glow", "dof", "motion_blur", "motion_vectors",
                             "label_matte", "contour", "filter", "exposure_gamma"}) {
        test::TempDir out;
        const fs::path scene = test::source_dir() / "scenes/shaders" / (std::string(name) + ".mi");
        ASSERT_TRUE(fs::exists(scene)) << scene;
        std::string quoted = "\"";
        quoted += name;
        quoted += '"';
        EXPECT_NE(test::read_text(scene).find(quoted), std::string::npos);
        const auto r = render(scene, out.path(), "--resolution 48 32");
        EXPECT_EQ(r.exit_code, 0) << name << "\n" << r.err;
        EXPECT_FALSE(fs::is_empty(out.path())) << name;
    }
}

}  // namespace
}  // namespace fbtrace
