// End-to-end tests of every output statement form and of framebuffer blocks (SPEC.md §3)
// through build/fbtrace: options in any order, colorprofile, unknown keywords, fields, the
// define-and-use shader form, framebuffer blocks and their nearest types, user blocks, shared
// files, `link` beside a bare scene path, --strict and the last line's count.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "output/formats/exr.h"
#include "tests/e2e/e2e_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;
using test::plane_scene;
using test::read_image;
using test::render;

// A plane tilted about X (depth changes from row to row) seen by a 12 × 9 camera, label 3,
// with `camera` lines in its camera block.
std::string tilted_scene(const std::string& camera) {
    return "options \"opt\"\n  samples 0 0\nend options\n"
           "light \"l\" \"mib_light_infinite\" ( \"color\" 1 1 1 ) direction 0 0 -1 end light\n"
           "instance \"l_i\" \"l\" end instance\n"
           "material \"m\" \"mib_illum_lambert\" ( \"diffuse\" 0.5 0.6 0.7 ) end material\n"
           "camera \"cam\"\n" +
           camera +
           "  focal 1 aperture 1 aspect 1.3333333 resolution 12 9\nend camera\n"
           "instance \"cam_i\" \"cam\" end instance\n"
           "object \"plane\" tag 3 group -20 -20 -3  20 -20 -3  20 20 -9  -20 20 -9 "
           "v 0 v 1 v 2 v 3 c 0 1 2 3 end group end object\n"
           "instance \"plane_i\" \"plane\" material \"m\" end instance\n"
           "instgroup \"root\" \"cam_i\" \"l_i\" \"plane_i\" end instgroup\n"
           "render \"root\" \"cam_i\" \"opt\"\n";
}

test::RunResult render_text(const test::TempDir& dir, const std::string& scene,
                            const std::string& extra = "") {
    test::write_text(dir / "s.mi", scene);
    return render(dir / "s.mi", dir.path(), extra);
}

bool same_bytes(const fs::path& a, const fs::path& b) {
    return test::read_bytes(a) == test::read_bytes(b);
}

TEST(Statements, ColorprofileKeepsEveryStatement) {
    test::TempDir dir;
    const auto r = render_text(dir, tilted_scene("  output \"+rgba\" \"ct\" \"plain.ct\"\n"
                                                 "  output colorprofile \"lin\" \"+rgba\" \"ct\" "
                                                 "\"profiled.ct\"\n"
                                                 "  output \"z\" \"zt\" \"depth.zt\"\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("s.mi:9:10: warning: colorprofile \"lin\" is not applied"),
              std::string::npos)
        << r.err;
    // The statement before it, itself and the one after it are all written.
    EXPECT_TRUE(fs::exists(dir / "plain.ct")) << r.err;
    EXPECT_TRUE(fs::exists(dir / "depth.zt")) << r.err;
    ASSERT_TRUE(fs::exists(dir / "profiled.ct")) << r.err;
    EXPECT_TRUE(same_bytes(dir / "plain.ct", dir / "profiled.ct"));
}

TEST(Statements, OptionsInAnyOrderAndUnknownWordsKeepTheStatement) {
    test::TempDir dir;
    const auto r =
        render_text(dir, tilted_scene("  output \"rgb\" quality 80 \"jpg\" dpi 150 \"q.jpg\"\n"
                                      "  output \"rgba\" compress \"rle\" dod \"exr\" \"d.exr\"\n"
                                      "  output sharpness 3 \"+rgba\" \"ct\" \"unknown.ct\"\n"
                                      "  output \"+rgba\" \"ct\" \"plain.ct\"\n"
                                      "  colorprofile \"camera-level\"\n"
                                      "  frobnicate 1 2 3\n"
                                      "  output \"z\" \"zt\" \"z.zt\"\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("warning: \"sharpness\" in output statements is not supported"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("warning: \"frobnicate\" in camera blocks is not supported"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("warning: dod ignored"), std::string::npos) << r.err;
    for (const char* f : {"q.jpg", "d.exr", "unknown.ct", "plain.ct", "z.zt"})
        EXPECT_TRUE(fs::exists(dir / f)) << f << "\n" << r.err;
    EXPECT_TRUE(same_bytes(dir / "unknown.ct", dir / "plain.ct"));
    EXPECT_EQ(read_image(dir / "q.jpg").type, fb::DataTypeId::kRgb);
}

// fbtrace's `infinite`: the exr statement writes no-hit depth as +inf, the others keep 0; the
// hits and every other statement are untouched. The tilted plane, half of it beyond the far
// clip, misses there.
// `ranks N` sets a statement's Cryptomatte pairs (1 to 32); elsewhere it warns, and a
// Cryptomatte type outside exr is refused with the formats that hold it.
TEST(Statements, RanksSetTheCryptomattePairsAndAreCheckedWhereWritten) {
    test::TempDir dir;
    auto r =
        render_text(dir, tilted_scene("  output \"crypto_object\" \"exr\" ranks 0 \"a.exr\"\n"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find(":8:"), std::string::npos) << r.err;  // the statement's line
    EXPECT_NE(r.err.find("error: ranks must be 1 to 32, found 0"), std::string::npos) << r.err;
    r = render_text(dir, tilted_scene("  output \"crypto_label\" \"tt\" \"a.tt\"\n"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("\"tt\" does not accept type \"crypto_label\""), std::string::npos)
        << r.err;
    r = render_text(dir, tilted_scene("  output \"rgba\" \"exr\" ranks 3 \"c.exr\"\n"
                                      "  output \"crypto_object\" \"exr\" ranks 3 \"d.exr\"\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("warning: ranks ignored: the statement writes no Cryptomatte type"),
              std::string::npos)
        << r.err;
    r = render_text(dir, tilted_scene("  output \"rgba\" \"exr\" rankdata \"e.exr\"\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("warning: rankdata ignored: the statement writes no Cryptomatte type"),
              std::string::npos)
        << r.err;
    std::string error;
    const auto layers = output::exr_format().read_layers(test::read_bytes(dir / "d.exr"),
                                                         (dir / "d.exr").string(), error);
    ASSERT_TRUE(layers) << error;
    ASSERT_EQ(layers->size(), 1u);
    EXPECT_EQ(
        layers->front().channels,
        (std::vector<std::string>{"CryptoObject00.R", "CryptoObject00.G", "CryptoObject00.B",
                                  "CryptoObject00.A", "CryptoObject01.R", "CryptoObject01.G"}));
}

TEST(Statements, InfiniteWritesNoHitDepthAsInfinityInExrOnly) {
    test::TempDir dir;
    const auto r = render_text(dir, tilted_scene("  clip 0.1 6\n"
                                                 "  output \"+z\" \"exr\" infinite \"inf.exr\"\n"
                                                 "  output \"+z\" \"exr\" \"zero.exr\"\n"
                                                 "  output \"z\" \"zt\" infinite \"z.zt\"\n"
                                                 "  framebuffer \"fb\" datatype \"z\" "
                                                 "filetype \"exr\" filename \"block.exr\" "
                                                 "infinite on\n"
                                                 "  output \"z\" \"zt\" \"plain.zt\"\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("warning: infinite ignored: format \"zt\" writes no-hit depth as "
                         "mental ray does, 0"),
              std::string::npos)
        << r.err;
    EXPECT_TRUE(same_bytes(dir / "z.zt", dir / "plain.zt"));
    // OpenImageIO's reader: +inf exactly where the default file has 0, the same depths elsewhere.
    const std::string script =
        "import sys, math\n"
        "import OpenImageIO as oiio\n"
        "def z(p):\n"
        "    i = oiio.ImageInput.open(p)\n"
        "    return i.read_image(0, 0, i.spec().channelindex('Z'), "
        "i.spec().channelindex('Z') + 1, oiio.FLOAT).flatten()\n"
        "a, b, c = z(sys.argv[1]), z(sys.argv[2]), z(sys.argv[3])\n"
        "miss = sum(1 for v in b if v == 0)\n"
        "same = all((math.isinf(x) and x > 0) if y == 0 else x == y for x, y in zip(a, b))\n"
        "print(miss, len(b) - miss, same, list(a) == list(c))\n";
    const auto py = test::run("/usr/bin/python3 -c " + test::shell_quote(script) + " " +
                              test::shell_quote((dir / "inf.exr").string()) + " " +
                              test::shell_quote((dir / "zero.exr").string()) + " " +
                              test::shell_quote((dir / "block.exr").string()));
    ASSERT_EQ(py.exit_code, 0) << "OpenImageIO Python (python3-openimageio): " << py.err;
    int misses = 0, hits = 0;
    char same[8] = {}, block[8] = {};
    ASSERT_EQ(std::sscanf(py.out.c_str(), "%d %d %7s %7s", &misses, &hits, same, block), 4)
        << py.out;
    EXPECT_GT(misses, 0) << py.out;
    EXPECT_GT(hits, 0) << py.out;
    EXPECT_STREQ(same, "True") << py.out;
    EXPECT_STREQ(block, "True") << py.out;  // the framebuffer block's `infinite on`
    // fbtrace reads +inf as its no hit, 0: both files give the same z buffer back.
    EXPECT_EQ(read_image(dir / "inf.exr").bytes, read_image(dir / "zero.exr").bytes);
}

TEST(Statements, DpiIsStoredByTheFormatsThatHaveAResolution) {
    test::TempDir dir;
    const auto r = render_text(dir, tilted_scene("  output \"rgb\" dpi 300 \"tif\" \"a.tif\"\n"
                                                 "  output \"rgba\" \"png\" dpi 150 \"a.png\"\n"
                                                 "  output dpi 240 \"jpg\" \"a.jpg\"\n"
                                                 "  output \"bmp\" \"a.bmp\" \n"
                                                 "  output dpi 600 \"bmp\" \"b.bmp\"\n"
                                                 "  output \"z\" dpi 72 \"zt\" \"a.zt\"\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("s.mi:13:3: warning: dpi ignored: format \"zt\" stores no resolution"),
              std::string::npos)
        << r.err;
    // Read by independent readers (tools/setup test installs both): libtiff's tiffdump and
    // Pillow, which reports TIFF's XResolution, PNG's pHYs and JFIF's density as dpi.
    const auto tiff = test::run("tiffdump " + test::shell_quote((dir / "a.tif").string()));
    ASSERT_EQ(tiff.exit_code, 0) << tiff.err;
    EXPECT_NE(tiff.out.find("XResolution (282) RATIONAL (5) 1<300>"), std::string::npos)
        << tiff.out;
    EXPECT_NE(tiff.out.find("ResolutionUnit (296) SHORT (3) 1<2>"), std::string::npos)
        << tiff.out;  // 2: inches
    const auto dpi = [&](const char* file) {
        const auto p = test::run(
            "/usr/bin/python3 -c \"from PIL import Image; "
            "print(round(Image.open('" +
            (dir / file).string() + "').info['dpi'][0]))\"");
        EXPECT_EQ(p.exit_code, 0) << file << ": " << p.err;
        return p.out;
    };
    EXPECT_EQ(dpi("a.png"), "150\n");
    EXPECT_EQ(dpi("a.jpg"), "240\n");
    EXPECT_EQ(dpi("b.bmp"), "600\n");
    EXPECT_EQ(dpi("a.bmp"), "72\n");  // without dpi: 2835 pixels per metre, as before
}

TEST(Statements, EvenAndOddFieldsHoldEveryOtherScanLineFromTheTop) {
    test::TempDir dir;
    const auto r = render_text(dir, tilted_scene("  output \"z\" \"zt\" \"frame.zt\"\n"
                                                 "  output \"z\" even \"zt\" \"even.zt\"\n"
                                                 "  output \"z\" \"zt\" odd \"odd.zt\"\n"
                                                 "  output \"-tag\" odd \"tt\" \"odd.tt\"\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fb::TypedImage frame = read_image(dir / "frame.zt");
    const fb::TypedImage even = read_image(dir / "even.zt");
    const fb::TypedImage odd = read_image(dir / "odd.zt");
    ASSERT_EQ(frame.height, 9);
    ASSERT_EQ(even.height, 5);  // lines 0, 2, 4, 6, 8 from the top
    ASSERT_EQ(odd.height, 4);   // lines 1, 3, 5, 7
    ASSERT_EQ(even.width, 12);
    // Row y (0 = bottom) of the frame is line 8 - y from the top.
    for (int x = 0; x < 12; ++x) {
        for (int k = 0; k < 5; ++k)
            EXPECT_EQ(even.float_at(x, 4 - k, 0), frame.float_at(x, 8 - 2 * k, 0)) << x << " " << k;
        for (int k = 0; k < 4; ++k)
            EXPECT_EQ(odd.float_at(x, 3 - k, 0), frame.float_at(x, 7 - 2 * k, 0)) << x << " " << k;
    }
    EXPECT_NE(frame.float_at(0, 0, 0), frame.float_at(0, 8, 0));  // the rows do differ
    EXPECT_EQ(read_image(dir / "odd.tt").height, 4);
}

TEST(Statements, AFieldOfAOneRowImageIsAnError) {
    test::TempDir dir;
    const auto r = render_text(dir, tilted_scene("  output \"z\" odd \"zt\" \"odd.zt\"\n"),
                               "--resolution 12 1");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("odd field: an image of one row has no second field"), std::string::npos)
        << r.err;
}

TEST(Statements, DefineAndUseShaderIsTheNamedShader) {
    test::TempDir dir;
    const auto r = render_text(
        dir, plane_scene("  output \"+rgba\" = \"fade\"\n"
                         "  output \"rgba_fp\" \"ct\" \"named.ct\"\n"
                         "  output \"+rgba\" = shader \"fade2\" \"depth_fade\" ( \"tnear\" 4, "
                         "\"tfar\" 6 )\n"
                         "  output \"rgba_fp\" \"ct\" \"defined.ct\"\n"
                         "  output = incremental shader \"fade2\" \"depth_fade\" ( \"tnear\" 0, "
                         "\"tfar\" 10 )\n"
                         "  output \"rgba_fp\" \"ct\" \"redefined.ct\"\n",
                         "shader \"fade\" \"depth_fade\" ( \"tnear\" 4, \"tfar\" 6 )\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fb::TypedImage named = read_image(dir / "named.ct");
    const fb::TypedImage defined = read_image(dir / "defined.ct");
    const fb::TypedImage redefined = read_image(dir / "redefined.ct");
    // Depth 5: half way from 4 to 6 halves the colour once more; 0 to 10 halves it again.
    EXPECT_NEAR(defined.float_at(3, 3, 0), 0.5 * named.float_at(3, 3, 0), 1e-6);
    EXPECT_NEAR(redefined.float_at(3, 3, 0), 0.5 * defined.float_at(3, 3, 0), 1e-6);
}

// A camera with framebuffer blocks over the tilted plane.
TEST(Framebuffers, BlocksWriteAfterTheStatementsInTheirNearestTypes) {
    test::TempDir dir;
    const auto r = render_text(
        dir, tilted_scene("  framebuffer \"beauty\" datatype \"rgb_fp\" filetype \"jpg\"\n"
                          "      filename \"shots/beauty.jpg\" quality 95\n"
                          "  framebuffer \"depth\" datatype \"z\" filename \"depth.zt\" "
                          "filetype \"zt\"\n"
                          "  framebuffer \"plain\" datatype \"rgba\" filename \"plain.rla\"\n"
                          "  framebuffer \"last\" datatype \"rgba\" filtering off filename "
                          "\"last.ct\" filetype \"ct\"\n"
                          "  output \"-rgba\" \"ct\" \"minus.ct\"\n"
                          "  output \"z\" \"zt\" \"z.zt\"\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("warning: framebuffer \"beauty\": \"jpg\" cannot hold \"rgb_fp\"; "
                         "writing \"rgb\" instead"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(read_image(dir / "shots/beauty.jpg").type, fb::DataTypeId::kRgb);
    EXPECT_TRUE(same_bytes(dir / "depth.zt", dir / "z.zt"));
    // No filetype: RLA, mental ray's default.
    const auto rla = test::read_bytes(dir / "plain.rla");
    EXPECT_EQ(output::detect_format(rla, "x")->keyword, "rla");
    // filtering off is the `-` of an output statement.
    EXPECT_TRUE(same_bytes(dir / "last.ct", dir / "minus.ct"));
    EXPECT_NE(r.err.find("6 files written, 0 output statements skipped (exit 0)"),
              std::string::npos)
        << r.err;
}

TEST(Framebuffers, ALaterBlockOfTheSameNameEditsIt) {
    test::TempDir dir;
    const auto r = render_text(
        dir, tilted_scene("  framebuffer \"main\" datatype \"rgba_fp\" filetype \"ct\"\n"
                          "  framebuffer \"main\" filename \"main.ct\"\n"
                          "  framebuffer \"main\" premultiplied off\n"
                          "  output \"rgba_fp\" \"ct\" \"pre.ct\"\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fb::TypedImage main = read_image(dir / "main.ct");
    EXPECT_EQ(main.type, fb::DataTypeId::kRgbaFp);
    const fb::TypedImage pre = read_image(dir / "pre.ct");
    ASSERT_EQ(main.width, pre.width);
    // The plane is opaque; where alpha < 1 (none here) the two would differ. Both name the
    // same values: the block kept its type and filetype and took the later filename.
    EXPECT_EQ(main.float_at(5, 5, 1), pre.float_at(5, 5, 1));
}

TEST(Framebuffers, BlocksNamingOneFileWriteItsLayersTogether) {
    test::TempDir dir;
    const auto r = render_text(
        dir, tilted_scene("  framebuffer \"colour\" datatype \"rgba_h\" filetype \"exr\" "
                          "filename \"all.exr\"\n"
                          "  framebuffer \"depth\" datatype \"z\" filetype \"exr\" filename "
                          "\"all.exr\"\n"
                          "  framebuffer \"label\" datatype \"tag\" filetype \"exr\" filename "
                          "\"all.exr\"\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto bytes = test::read_bytes(dir / "all.exr");
    const output::FormatDesc* exr = output::find_format("exr");
    std::string error;
    const auto layers = exr->read_layers(bytes, "all.exr", error);
    ASSERT_TRUE(layers) << error;
    ASSERT_EQ(layers->size(), 3u);
    EXPECT_EQ((*layers)[0].label, "RGBA");
    EXPECT_EQ((*layers)[1].label, "Z");
    EXPECT_EQ((*layers)[2].image.uint_at(5, 5, 0), 3u);
}

TEST(Framebuffers, BlocksNamingOneFileOfASingleBufferFormatAreAnError) {
    test::TempDir dir;
    const auto r = render_text(
        dir, tilted_scene("  framebuffer \"a\" datatype \"rgba\" filetype \"png\" filename "
                          "\"x.png\"\n"
                          "  framebuffer \"b\" datatype \"z\" filetype \"zt\" filename "
                          "\"x.png\"\n"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("framebuffer \"b\" writes \"x.png\" as \"zt\", but framebuffer \"a\" "
                         "writes it as \"png\""),
              std::string::npos)
        << r.err;
}

TEST(Framebuffers, AUserBlockIsAUserBufferThatShadersAndFilesShare) {
    test::TempDir dir;
    // "glow" is a user buffer (nothing renders into it: zero), which the exposure shader's
    // string parameter names as its target; the file then holds what the shader left.
    const auto r = render_text(
        dir, plane_scene("  framebuffer \"glow\" datatype \"rgba_fp\" user on filename "
                         "\"glow.ct\" filetype \"ct\"\n"
                         "  framebuffer \"main\" datatype \"rgba_fp\" primary on\n"
                         "  output \"rgba_fp\" \"ct\" \"before.ct\"\n"
                         "  output \"exposure_gamma\" ( \"exposure\" -1, \"buffer\" \"main\" )\n"
                         "  output \"rgba_fp\" \"ct\" \"after.ct\"\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fb::TypedImage glow = read_image(dir / "glow.ct");
    EXPECT_EQ(glow.type, fb::DataTypeId::kRgbaFp);
    EXPECT_EQ(glow.float_at(3, 3, 0), 0.0f);
    EXPECT_NEAR(read_image(dir / "after.ct").float_at(3, 3, 0),
                0.5 * read_image(dir / "before.ct").float_at(3, 3, 0), 1e-6);
}

TEST(Framebuffers, UserBlocksNeedAFreeUserBuffer) {
    test::TempDir dir;
    std::string options;
    for (int n = 0; n < 8; ++n)
        options += "  frame buffer " + std::to_string(n) + " \"rgba\"\n";
    std::string scene = plane_scene(
        "  framebuffer \"extra\" datatype \"rgba\" user on filename "
        "\"extra.ct\" filetype \"ct\"\n",
        "", options);
    // plane_scene declares frame buffer 1 itself; the eight above replace it.
    const auto r = render_text(dir, scene);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("framebuffer \"extra\" is a user frame buffer, but fb0 to fb7 are all "
                         "declared already"),
              std::string::npos)
        << r.err;
}

TEST(Shaders, LinkFindsTheLibraryBesideABareScenePath) {
    test::TempDir dir;
    fs::copy_file(test::binary_dir() / "tests/shaders/depth_tint.so", dir / "depth_tint.so");
    test::write_text(dir / "scene.mi",
                     plane_scene("  output \"fb1\" \"depth_tint\" ( \"near\" 2, \"far\" 8 )\n"
                                 "  output \"fb1\" \"ct\" \"ids.ct\"\n",
                                 "link \"depth_tint.so\"\n"));
    // From the scene's own folder, with the scene named without one.
    const auto r = test::run("cd " + test::shell_quote(dir.path().string()) + " && " +
                             test::shell_quote((test::binary_dir() / "fbtrace").string()) +
                             " scene.mi --outdir out");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err.find("cannot"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("1 file written, 0 output statements skipped (exit 0)"), std::string::npos)
        << r.err;
    EXPECT_TRUE(fs::exists(dir / "out/ids.ct"));
}

TEST(Shaders, SkippedStatementsAreCountedAndStrictMakesThemErrors) {
    test::TempDir dir;
    const std::string scene = plane_scene(
                                  "  output \"maya_shaderglow\" ( \"glowType\" 1 )\n"
                                  "  output = \"glow\"\n"
                                  "  output \"+rgba\" \"ct\" \"a.ct\"\n",
                                  "", "") +
                              "shader \"glow\" \"mayaGlow\" ( )\n";
    auto r = render_text(dir, scene);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    // The last line says what happened.
    const std::string last = r.err.substr(r.err.rfind('\n', r.err.size() - 2) + 1);
    EXPECT_EQ(last,
              "fbtrace: 1 file written, 2 output statements skipped (unknown or unloadable "
              "shaders; --strict makes this exit 2) (exit 0)\n")
        << r.err;
    fs::remove(dir / "a.ct");
    r = render_text(dir, scene, "--strict");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("error: unknown output shader \"maya_shaderglow\""), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("nothing rendered (exit 2)"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "a.ct"));
}

}  // namespace
}  // namespace fbtrace
