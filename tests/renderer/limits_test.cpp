// Limits (renderer/limits.h) and --safe's confinement (renderer/confine.h): sizes, defaults,
// the frame's planned bytes, and each limit of the parser and the instance tree.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "framebuffers/frame_buffer_set.h"
#include "framebuffers/sample_block.h"
#include "renderer/confine.h"
#include "renderer/limits.h"
#include "renderer/mi/parser.h"
#include "renderer/world.h"
#include "tests/support/test_support.h"

namespace fbtrace::render {
namespace {

namespace fs = std::filesystem;

TEST(Limits, SizesReadWithBinarySuffixes) {
    EXPECT_EQ(parse_size("512"), 512u);
    EXPECT_EQ(parse_size("4k"), 4096u);
    EXPECT_EQ(parse_size("512M"), std::uint64_t(512) << 20);
    EXPECT_EQ(parse_size("2G"), std::uint64_t(2) << 30);
    EXPECT_EQ(parse_size("1.5T"), std::uint64_t(3) << 39);
    for (const char* bad : {"", "G", "2GB", "-1", "0", "2X", "1e3", "0.1", "99999999999T"})
        EXPECT_FALSE(parse_size(bad)) << bad;
}

TEST(Limits, ReadableBytes) {
    EXPECT_EQ(readable_bytes(512), "512 B");
    EXPECT_EQ(readable_bytes(3584), "3.5 KiB");
    EXPECT_EQ(readable_bytes(std::uint64_t(65535) * 65535 * 16), "64.0 GiB");
}

TEST(Limits, SafeLowersEveryFigureAndMaxMemoryWins) {
    const Limits normal = Limits::for_run(false, std::nullopt);
    const Limits safe = Limits::for_run(true, std::nullopt);
    std::string source;
    EXPECT_EQ(normal.memory, available_memory(source));
    EXPECT_EQ(normal.memory_source, source);
    EXPECT_GT(normal.memory, 0u);
    EXPECT_EQ(normal.max_obj_bytes, normal.memory);
    EXPECT_LE(safe.memory, std::uint64_t(2) << 30);
    EXPECT_EQ(safe.max_sample_level, 4);
    EXPECT_EQ(safe.max_include_depth, 8);
    EXPECT_EQ(safe.max_instgroup_depth, 16);
    EXPECT_EQ(safe.max_polygon_vertices, 10000u);
    EXPECT_EQ(safe.max_obj_bytes, std::min<std::uint64_t>(256u << 20, safe.memory));
    EXPECT_LT(safe.max_sample_level, normal.max_sample_level);
    EXPECT_LT(safe.max_include_depth, normal.max_include_depth);
    EXPECT_LT(safe.max_instgroup_depth, normal.max_instgroup_depth);
    EXPECT_LT(safe.max_polygon_vertices, normal.max_polygon_vertices);
    const Limits given = Limits::for_run(true, std::uint64_t(8) << 30);
    EXPECT_EQ(given.memory, std::uint64_t(8) << 30);
    EXPECT_EQ(given.memory_source, "--max-memory");
    EXPECT_EQ(given.max_obj_bytes, 256u << 20);  // --safe's OBJ limit still holds
}

TEST(Limits, PlannedBytesAreWhatTheBuffersTake) {
    fb::Plan plan;
    plan.request(fb::BufferId::kRgba, fb::Interp::kInterpolate, fb::Precision::k8);
    plan.request(fb::BufferId::kZ, fb::Interp::kLast, fb::Precision::kFloat);
    plan.request(fb::BufferId::kZ, fb::Interp::kInterpolate, fb::Precision::kFloat);
    plan.request(fb::BufferId::kTag, fb::Interp::kLast, fb::Precision::kFloat);
    std::size_t planes = 0;
    const std::uint64_t bytes = fb::FrameBufferSet::planned_bytes(plan, 37, 11, &planes);
    const fb::FrameBufferSet set(plan, 37, 11);
    EXPECT_EQ(bytes, set.bytes());
    EXPECT_EQ(planes, set.planes().size());
    EXPECT_EQ(planes, 4u);
    // 65535 x 65535 with the same plan: computed, never allocated.
    EXPECT_EQ(fb::FrameBufferSet::planned_bytes(plan, 65535, 65535),
              std::uint64_t(65535) * 65535 * (4 + 1 + 1 + 1) * 4);
}

TEST(Limits, BytesPerSampleFollowTheColumns) {
    fb::Plan plan;
    plan.request(fb::BufferId::kRgba, fb::Interp::kInterpolate, fb::Precision::k8);
    const std::size_t rgba = fb::SampleBlock::bytes_per_sample(plan.channels(), plan);
    EXPECT_EQ(rgba, (2 + 4) * sizeof(float));
    plan.request(fb::BufferId::kN, fb::Interp::kInterpolate, fb::Precision::kFloat);
    EXPECT_EQ(fb::SampleBlock::bytes_per_sample(plan.channels(), plan), rgba + 3 * sizeof(float));
}

// Whether the formatted diagnostics (locations included) hold `text`.
bool has(const Diagnostics& diags, const std::string& text) {
    return diags.format().find(text) != std::string::npos;
}

// The parser with limits as given.
std::optional<SceneDesc> parse(const std::string& text, const Limits& limits, Diagnostics& diags,
                               const fs::path& dir = {}) {
    mi::ParseOptions options;
    options.limits = limits;
    return mi::parse_scene_text(text, "t.mi", dir, options, diags);
}

TEST(Limits, SampleLevelAboveTheLimitIsALocatedError) {
    Limits limits;
    limits.max_sample_level = 3;
    Diagnostics diags;
    EXPECT_FALSE(parse("options \"o\"\n  samples 0 4\nend options\n", limits, diags));
    EXPECT_TRUE(has(diags,
                    "t.mi:2:3: error: samples: level 4 is more than the limit of "
                    "level 3 (64 samples per pixel)"))
        << diags.format();
    Diagnostics one;  // `samples N` is N-2 .. N
    EXPECT_FALSE(parse("options \"o\" samples 9 end options\n", Limits{}, one));
    EXPECT_TRUE(has(one, "level 9 is more than the limit of level 8")) << one.format();
    Diagnostics low;
    EXPECT_FALSE(parse("options \"o\" samples -9 0 end options\n", Limits{}, low));
    EXPECT_TRUE(has(low, "level -9 is below -8")) << low.format();
    Diagnostics ok;
    EXPECT_TRUE(parse("options \"o\" samples -8 3 end options\n", limits, ok)) << ok.format();
}

TEST(Limits, FilterWiderThanTheLimitIsALocatedError) {
    // Once an abort: a 3e9-pixel gauss overflowed the filter's halo and its weight table.
    Diagnostics diags;
    EXPECT_FALSE(parse("options \"o\"\n  filter gauss 3e9 3e9\nend options\n", Limits{}, diags));
    EXPECT_TRUE(has(diags, "t.mi:2:3: error: filter width and height must not exceed 256 pixels"))
        << diags.format();
    Diagnostics ok;
    EXPECT_TRUE(parse("options \"o\" filter gauss 256 4 end options\n", Limits{}, ok))
        << ok.format();
}

std::string polygon_scene(int vertices) {
    std::string s = "object \"o\" group\n";
    for (int i = 0; i < vertices; ++i)
        s += std::to_string(i) + " " + std::to_string(i * i % 7) + " 0\n";
    for (int i = 0; i < vertices; ++i)
        s += "v " + std::to_string(i) + "\n";
    s += "c";
    for (int i = 0; i < vertices; ++i)
        s += " " + std::to_string(i);
    return s + "\nend group end object\n";
}

TEST(Limits, PolygonWithMoreVerticesThanTheLimitIsALocatedError) {
    Limits limits;
    limits.max_polygon_vertices = 5;
    Diagnostics ok;
    EXPECT_TRUE(parse(polygon_scene(5), limits, ok)) << ok.format();
    Diagnostics diags;
    EXPECT_FALSE(parse(polygon_scene(6), limits, diags));
    EXPECT_TRUE(has(diags,
                    "t.mi:14:1: error: a polygon of 6 vertices (its holes' included) "
                    "is more than the limit of 5"))
        << diags.format();
    limits.safe = true;
    Diagnostics safe;
    EXPECT_FALSE(parse(polygon_scene(6), limits, safe));
    EXPECT_TRUE(has(safe, "(--safe lowered it from 1000000)")) << safe.format();
}

TEST(Limits, IncludeDepthFollowsTheLimits) {
    test::TempDir dir;
    for (int i = 0; i < 4; ++i)
        test::write_text(dir / ("f" + std::to_string(i) + ".mi"),
                         "$include \"f" + std::to_string(i + 1) + ".mi\"\n");
    test::write_text(dir / "f4.mi", "options \"o\" end options\n");
    Limits limits;
    limits.max_include_depth = 3;
    limits.safe = true;
    Diagnostics diags;
    EXPECT_FALSE(parse("$include \"f0.mi\"\n", limits, diags, dir.path()));
    EXPECT_TRUE(has(diags,
                    "error: includes nested deeper than 3 levels (--safe lowered it "
                    "from 32)"))
        << diags.format();
    limits.max_include_depth = 5;
    Diagnostics ok;
    EXPECT_TRUE(parse("$include \"f0.mi\"\n", limits, ok, dir.path())) << ok.format();
}

TEST(Limits, ObjLargerThanTheLimitIsRefusedBeforeReading) {
    test::TempDir dir;
    std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    test::write_text(dir / "m.obj", obj);
    const std::string scene = "object \"o\"\n  file \"m.obj\"\nend object\n";
    Limits limits;
    limits.max_obj_bytes = obj.size();
    Diagnostics ok;
    EXPECT_TRUE(parse(scene, limits, ok, dir.path())) << ok.format();
    limits.max_obj_bytes = obj.size() - 1;
    limits.memory_source = "physical memory";
    Diagnostics diags;
    EXPECT_FALSE(parse(scene, limits, diags, dir.path()));
    EXPECT_TRUE(has(diags, "t.mi:2:3: error: OBJ file \"" + (dir / "m.obj").string() +
                               "\" is 32 B, more than the limit of 31 B (the memory limit, "
                               "physical memory; --max-memory raises it)"))
        << diags.format();
}

// Instgroups g0 .. g<depth-1>, each holding the next `width` times; g<depth-1> holds the
// camera instance.
std::string nested_groups(int depth, int width) {
    std::string s =
        "options \"opt\" end options\ncamera \"cam\" resolution 4 4 end camera\n"
        "instance \"cam_i\" \"cam\" end instance\n";
    s += "instgroup \"g" + std::to_string(depth - 1) + "\" \"cam_i\" end instgroup\n";
    for (int g = depth - 2; g >= 0; --g) {
        for (int k = 0; k < width; ++k)
            s += "instance \"i" + std::to_string(g) + "_" + std::to_string(k) + "\" \"g" +
                 std::to_string(g + 1) + "\" end instance\n";
        s += "instgroup \"g" + std::to_string(g) + "\"";
        for (int k = 0; k < width; ++k)
            s += " \"i" + std::to_string(g) + "_" + std::to_string(k) + "\"";
        s += " end instgroup\n";
    }
    return s + "render \"g0\" \"cam_i\" \"opt\"\n";
}

// Parses `text` and flattens its first render with `limits`: the flattening's diagnostics;
// `built` says whether a world came out.
Diagnostics flatten(const std::string& text, const Limits& limits, bool& built) {
    Diagnostics parsed;
    const auto scene = parse(text, Limits{}, parsed);
    EXPECT_TRUE(scene) << parsed.format();
    Diagnostics diags;
    built = scene && World::build(*scene, scene->renders[0], diags, limits).has_value();
    return diags;
}

// Flattening `text` with `limits` fails with the one error `expected`.
void expect_flattening_error(const std::string& text, const Limits& limits,
                             const std::string& expected) {
    bool built = true;
    const Diagnostics diags = flatten(text, limits, built);
    EXPECT_FALSE(built);
    EXPECT_TRUE(has(diags, expected)) << "expected: " << expected << "\n" << diags.format();
    EXPECT_EQ(diags.error_count(), 1);
}

TEST(Limits, InstgroupNestingDeeperThanTheLimitIsALocatedError) {
    Limits limits;
    limits.max_instgroup_depth = 4;
    expect_flattening_error(nested_groups(5, 1), limits,
                            "t.mi:4:1: error: instgroup \"g4\" is nested 5 levels deep, more "
                            "than the limit of 4");
    bool built = false;
    const Diagnostics ok = flatten(nested_groups(4, 1), limits, built);
    EXPECT_TRUE(built) << ok.format();
}

TEST(Limits, InstancesThatMultiplyStopAtTheMemoryLimit) {
    // 40 levels of two: 2^39 placements from a scene of a few kilobytes.
    Limits limits;
    limits.memory = std::uint64_t(64) << 20;
    limits.memory_source = "--max-memory";
    expect_flattening_error(nested_groups(40, 2), limits,
                            "error: the instance tree places more than 65536 instances, more "
                            "than 64.0 MiB (--max-memory) holds");
}

TEST(Confine, OutputNamesStayInTheOutputFolder) {
    test::TempDir dir;
    const fs::path out = dir / "out";
    fs::create_directories(out / "sub");
    fs::create_directories(dir / "elsewhere");
    fs::create_directory_symlink(dir / "elsewhere", out / "away");
    fs::create_directory_symlink(out / "sub", out / "near");
    fs::create_symlink(dir / "elsewhere" / "x.ct", out / "link.ct");
    std::string problem;
    EXPECT_EQ(confined_output("a.ct", out, problem), "a.ct");
    EXPECT_EQ(confined_output("sub/./b/../c.ct", out, problem), "sub/c.ct");
    EXPECT_EQ(confined_output("new/deeper/d.ct", out, problem), "new/deeper/d.ct");
    EXPECT_EQ(confined_output("near/e.ct", out, problem), "near/e.ct");
    EXPECT_FALSE(confined_output("/tmp/x.ct", out, problem));
    EXPECT_EQ(problem, "is an absolute path");
    EXPECT_FALSE(confined_output("../x.ct", out, problem));
    EXPECT_EQ(problem, "leaves the output folder");
    EXPECT_FALSE(confined_output("sub/../../x.ct", out, problem));
    EXPECT_FALSE(confined_output("away/x.ct", out, problem));
    EXPECT_EQ(problem, "leaves the output folder through a symbolic link");
    EXPECT_FALSE(confined_output("link.ct", out, problem));
    EXPECT_EQ(problem, "is a symbolic link");
    EXPECT_FALSE(confined_output(".", out, problem));
}

TEST(Confine, ReadRootsAreRealPaths) {
    test::TempDir dir;
    fs::create_directories(dir / "scene" / "sub");
    fs::create_directories(dir / "lib");
    fs::create_directories(dir / "other");
    fs::create_directory_symlink(dir / "other", dir / "scene" / "out_link");
    const auto roots = read_roots(dir / "scene", {dir / "lib"});
    EXPECT_TRUE(inside_any(dir / "scene" / "sub" / "a.mi", roots));
    EXPECT_TRUE(inside_any(dir / "lib" / "b.mi", roots));
    EXPECT_FALSE(inside_any(dir / "scene" / ".." / "other" / "c.mi", roots));
    EXPECT_FALSE(inside_any(dir / "scene" / "out_link" / "c.mi", roots));
    EXPECT_FALSE(inside_any("/etc/passwd", roots));
}

}  // namespace
}  // namespace fbtrace::render
