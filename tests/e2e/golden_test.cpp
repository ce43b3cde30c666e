// Tests of the golden comparer itself: scene discovery, thresholds, and that a comparison fails
// when it should and leaves actual, expected and difference images behind.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "output/formats/format.h"
#include "tests/e2e/golden/golden.h"
#include "tests/support/test_support.h"
#include "tools/image_io.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;
using golden::Verdict;

void save(const fs::path& path, const std::string& format, const fb::TypedImage& image) {
    std::string error;
    fs::create_directories(path.parent_path());
    ASSERT_TRUE(tools::save_image(path, *output::find_format(format), image, {}, error)) << error;
}

void write_bytes(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
    fs::create_directories(path.parent_path());
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    ASSERT_TRUE(out.good()) << path;
}

const golden::FileResult& result_for(const std::vector<golden::FileResult>& results,
                                     const std::string& name) {
    static const golden::FileResult kNone{"(none)", Verdict::kError, "not compared", {}};
    auto it = std::find_if(results.begin(), results.end(),
                           [&](const golden::FileResult& r) { return r.name == name; });
    EXPECT_NE(it, results.end()) << name;
    return it == results.end() ? kNone : *it;
}

// Each differing file leaves actual, expected and a difference picture that decodes to the
// image's size and is non-black exactly where the images differ.
void expect_three_images(const golden::FileResult& r, const fs::path& failures, int width,
                         int height) {
    ASSERT_EQ(r.artifacts.size(), 3u) << golden::describe({r});
    const fs::path stem = fs::path(r.name).stem();
    const std::string ext = fs::path(r.name).extension().string();
    EXPECT_TRUE(fs::exists(failures / (stem.string() + ".actual" + ext)));
    EXPECT_TRUE(fs::exists(failures / (stem.string() + ".expected" + ext)));
    std::string error;
    const auto diff = tools::load_image(failures / (stem.string() + ".diff.png"), error);
    ASSERT_TRUE(diff) << error;
    EXPECT_EQ(diff->image.width, width);
    EXPECT_EQ(diff->image.height, height);
    const bool any = std::any_of(diff->image.bytes.begin(), diff->image.bytes.end(),
                                 [](std::uint8_t v) { return v != 0; });
    EXPECT_TRUE(any);
}

TEST(Golden, FindsTheScenesAndSkipsIncludes) {
    const auto scenes = golden::find_scenes(test::source_dir());
    std::vector<std::string> ids;
    for (const auto& s : scenes)
        ids.push_back(s.id);
    for (const char* want : {"demo", "shaders/glow", "shaders/dof", "e2e/formats", "e2e/quantel"})
        EXPECT_NE(std::find(ids.begin(), ids.end(), want), ids.end()) << want;
    for (const char* include : {"shaders/common", "e2e/world"})
        EXPECT_EQ(std::find(ids.begin(), ids.end(), include), ids.end()) << include;
    EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
}

TEST(Golden, SceneIdsNameTheGoldenFolders) {
    const fs::path root = "/r";
    EXPECT_EQ(golden::scene_id(root, "/r/scenes/demo.mi"), "demo");
    EXPECT_EQ(golden::scene_id(root, "/r/scenes/shaders/glow.mi"), "shaders/glow");
    EXPECT_EQ(golden::scene_id(root, "/r/tests/e2e/scenes/formats.mi"), "e2e/formats");
    EXPECT_EQ(golden::golden_dir(root, "shaders/glow"), fs::path("/r/tests/golden/shaders/glow"));
}

TEST(Golden, RenderArgumentsComeFromTheGoldenLine) {
    test::TempDir dir;
    test::write_text(dir / "a.mi",
                     "# golden: --samples 0 0 --resolution 8 6\nrender \"r\" \"c\" \"o\"\n");
    test::write_text(dir / "b.mi", "# golden:\nrender \"r\" \"c\" \"o\"\n");
    test::write_text(dir / "c.mi", "render \"r\" \"c\" \"o\"\n");
    EXPECT_EQ(golden::render_args(dir / "a.mi"),
              (std::vector<std::string>{"--samples", "0", "0", "--resolution", "8", "6"}));
    EXPECT_TRUE(golden::render_args(dir / "b.mi").empty());
    EXPECT_EQ(golden::render_args(dir / "c.mi"), golden::kDefaultArgs);
    EXPECT_TRUE(golden::is_scene(dir / "c.mi"));
    test::write_text(dir / "inc.mi",
                     "# render \"r\" \"c\" \"o\" in a comment\nobject \"o\" end object\n");
    EXPECT_FALSE(golden::is_scene(dir / "inc.mi"));
}

TEST(Golden, ThresholdFilesParseAndReportLocatedErrors) {
    test::TempDir dir;
    std::string error;
    test::write_text(dir / "t.txt", "# comment\nbeauty.exr 0.002  # half float\n\nq.jpg 0.02\n");
    const auto t = golden::read_thresholds(dir / "t.txt", error);
    ASSERT_TRUE(t) << error;
    EXPECT_EQ(t->size(), 2u);
    EXPECT_DOUBLE_EQ(t->at("beauty.exr"), 0.002);
    EXPECT_DOUBLE_EQ(t->at("q.jpg"), 0.02);
    EXPECT_TRUE(golden::read_thresholds(dir / "absent.txt", error)->empty());

    test::write_text(dir / "bad.txt", "a.ct 0.1\nb.ct lots\n");
    EXPECT_FALSE(golden::read_thresholds(dir / "bad.txt", error));
    EXPECT_NE(error.find("bad.txt:2:6: error: expected a finite number"), std::string::npos)
        << error;
    test::write_text(dir / "neg.txt", "a.ct -1\n");
    EXPECT_FALSE(golden::read_thresholds(dir / "neg.txt", error));
    test::write_text(dir / "three.txt", "a.ct 1 2\n");
    EXPECT_FALSE(golden::read_thresholds(dir / "three.txt", error));
    EXPECT_NE(error.find("three.txt:1:8: error:"), std::string::npos) << error;
    test::write_text(dir / "twice.txt", "a.ct 1\na.ct 2\n");
    EXPECT_FALSE(golden::read_thresholds(dir / "twice.txt", error));
}

TEST(Golden, OneFlippedByteInAHandWrittenFileFails) {
    test::TempDir dir;
    const fb::TypedImage image = test::sample_image(fb::DataTypeId::kRgba, 7, 5);
    save(dir / "expected/beauty.ct", "ct", image);
    save(dir / "expected/same.tt", "tt", test::sample_image(fb::DataTypeId::kTag, 7, 5));
    fs::create_directories(dir / "actual");
    fs::copy_file(dir / "expected/same.tt", dir / "actual/same.tt");
    auto bytes = test::read_bytes(dir / "expected/beauty.ct");
    bytes[8 + 4 * 9 + 1] ^= 0x01;  // one bit of one channel of pixel 9
    write_bytes(dir / "actual/beauty.ct", bytes);

    const auto results =
        golden::compare_folders(dir / "actual", dir / "expected", {}, dir / "failures");
    EXPECT_FALSE(golden::all_pass(results));
    EXPECT_EQ(result_for(results, "same.tt").verdict, Verdict::kSame);
    const auto& r = result_for(results, "beauty.ct");
    EXPECT_EQ(r.verdict, Verdict::kDifferent);
    EXPECT_NE(r.detail.find("bytes differ from offset 45"), std::string::npos) << r.detail;
    expect_three_images(r, dir / "failures", 7, 5);
    EXPECT_NE(golden::describe(results).find("DIFFERENT beauty.ct"), std::string::npos);
}

TEST(Golden, FloatsPassWithinTheirThresholdAndFailBeyondIt) {
    test::TempDir dir;
    fb::TypedImage image = test::sample_image(fb::DataTypeId::kRgbaFp, 6, 4);
    for (int c = 0; c < 4; ++c)  // values the perturbation below moves by about 1e-4
        for (int x = 0; x < 6; ++x)
            image.set_float(x, 2, c, 0.25f * static_cast<float>(c + 1));
    save(dir / "expected/f.ct", "ct", image);
    image.set_float(3, 2, 1, image.float_at(3, 2, 1) + 1e-4f);
    save(dir / "actual/f.ct", "ct", image);

    auto results = golden::compare_folders(dir / "actual", dir / "expected", {{"f.ct", 1e-3}},
                                           dir / "fail-within");
    EXPECT_TRUE(golden::all_pass(results)) << golden::describe(results);
    EXPECT_EQ(result_for(results, "f.ct").verdict, Verdict::kWithin);
    EXPECT_FALSE(fs::exists(dir / "fail-within"));

    results = golden::compare_folders(dir / "actual", dir / "expected", {{"f.ct", 1e-5}},
                                      dir / "fail-beyond");
    EXPECT_FALSE(golden::all_pass(results));
    const auto& r = result_for(results, "f.ct");
    EXPECT_EQ(r.verdict, Verdict::kDifferent);
    EXPECT_NE(r.detail.find("over thresh"), std::string::npos) << r.detail;
    expect_three_images(r, dir / "fail-beyond", 6, 4);

    // Unlisted, the same hand-written file must match byte for byte.
    results = golden::compare_folders(dir / "actual", dir / "expected", {}, {});
    EXPECT_EQ(result_for(results, "f.ct").verdict, Verdict::kDifferent);
}

TEST(Golden, LibraryWrittenFormatsCompareDecodedPixels) {
    test::TempDir dir;
    // Two PPM files of the same pixels whose headers are spelled differently.
    std::vector<std::uint8_t> pixels;
    for (int i = 0; i < 4 * 3 * 3; ++i)
        pixels.push_back(static_cast<std::uint8_t>(i * 7));
    auto ppm = [&](const std::string& header) {
        std::vector<std::uint8_t> b(header.begin(), header.end());
        b.insert(b.end(), pixels.begin(), pixels.end());
        return b;
    };
    write_bytes(dir / "expected/p.ppm", ppm("P6\n4 3\n255\n"));
    write_bytes(dir / "actual/p.ppm", ppm("P6 4 3 255\n"));
    auto results = golden::compare_folders(dir / "actual", dir / "expected", {}, {});
    EXPECT_EQ(result_for(results, "p.ppm").verdict, Verdict::kWithin) << golden::describe(results);

    pixels[5] ^= 0x10;
    write_bytes(dir / "actual/p.ppm", ppm("P6 4 3 255\n"));
    results = golden::compare_folders(dir / "actual", dir / "expected", {}, dir / "failures");
    EXPECT_EQ(result_for(results, "p.ppm").verdict, Verdict::kDifferent);
    expect_three_images(result_for(results, "p.ppm"), dir / "failures", 4, 3);
}

TEST(Golden, MissingNewAndStaleThresholdLinesFail) {
    test::TempDir dir;
    save(dir / "expected/gone.st", "st", test::sample_image(fb::DataTypeId::kA, 3, 3));
    save(dir / "actual/extra.st", "st", test::sample_image(fb::DataTypeId::kA, 3, 3));
    const auto results =
        golden::compare_folders(dir / "actual", dir / "expected", {{"old.exr", 0.1}}, {});
    EXPECT_FALSE(golden::all_pass(results));
    EXPECT_EQ(result_for(results, "gone.st").verdict, Verdict::kMissing);
    EXPECT_EQ(result_for(results, "extra.st").verdict, Verdict::kNew);
    EXPECT_EQ(result_for(results, "old.exr").verdict, Verdict::kError);
}

TEST(Golden, ASceneWithoutGoldensFailsAndNamesTheUpdateCommand) {
    test::TempDir root;
    fs::create_directories(root / "scenes");
    test::write_text(root / "scenes/new.mi", "render \"root\" \"cam_i\" \"opt\"\n");
    std::string report;
    EXPECT_FALSE(golden::check_scene(root.path(), "/bin/false", root / "failures", "new", report));
    EXPECT_NE(report.find("has no goldens"), std::string::npos) << report;
    EXPECT_NE(report.find(golden::kUpdateCommand), std::string::npos) << report;

    report.clear();
    EXPECT_FALSE(golden::check_inventory(root.path(), {"new"}, report));
    EXPECT_NE(report.find("no goldens: run tools/update-goldens"), std::string::npos) << report;
    report.clear();
    EXPECT_FALSE(golden::check_inventory(root.path(), {}, report));
    EXPECT_NE(report.find("re-run cmake"), std::string::npos) << report;
}

TEST(Golden, GoldenFoldersWithoutASceneAreOrphans) {
    test::TempDir root;
    fs::create_directories(root / "scenes/shaders");
    test::write_text(root / "scenes/shaders/kept.mi", "render \"r\" \"c\" \"o\"\n");
    test::write_text(root / "tests/golden/README.md", "readme\n");
    save(root / "tests/golden/shaders/kept/a.st", "st",
         test::sample_image(fb::DataTypeId::kA, 2, 2));
    save(root / "tests/golden/old/b.st", "st", test::sample_image(fb::DataTypeId::kA, 2, 2));
    EXPECT_EQ(golden::orphan_golden_ids(root.path()), std::vector<std::string>{"old"});
    std::string report;
    EXPECT_FALSE(golden::check_inventory(root.path(), {"shaders/kept"}, report));
    EXPECT_NE(report.find("goldens without a scene"), std::string::npos) << report;
}

TEST(Golden, AFailedRenderFailsTheCheck) {
    test::TempDir root;
    fs::create_directories(root / "scenes");
    fs::create_directories(root / "tests/golden/broken");
    test::write_text(root / "scenes/broken.mi", "render \"root\" \"cam_i\" \"opt\"\n");
    std::string report;
    EXPECT_FALSE(golden::check_scene(root.path(), test::binary_dir() / "fbtrace", root / "failures",
                                     "broken", report));
    EXPECT_NE(report.find("render failed"), std::string::npos) << report;
    EXPECT_NE(report.find("FBTRACE_EMBREE_CONFIG=isa=avx2"), std::string::npos) << report;
}

}  // namespace
}  // namespace fbtrace
