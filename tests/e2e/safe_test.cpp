// --safe (docs/security.md): each promise of the threat model, and legitimate scenes that
// still render under it. Without --safe nothing changes (the tests named *WithoutSafe*).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "renderer/limits.h"
#include "tests/e2e/e2e_support.h"

namespace fbtrace::test {
namespace {

namespace fs = std::filesystem;

// A scene folder (dir/scene/s.mi) and an output folder (dir/out) beside each other, and a
// folder outside both (dir/elsewhere).
struct Layout {
    TempDir dir;
    fs::path scene = dir / "scene";
    fs::path out = dir / "out";
    fs::path elsewhere = dir / "elsewhere";
    Layout() {
        fs::create_directories(scene);
        fs::create_directories(out);
        fs::create_directories(elsewhere);
    }
    // Writes s.mi (`prefix` lines, then the plane scene with `outputs`) and renders it.
    RunResult run(const std::string& outputs, const std::string& extra = "--safe",
                  const std::string& prefix = "") {
        write_text(scene / "s.mi", prefix + plane_scene(outputs));
        return render(scene / "s.mi", out, extra);
    }
};

bool has(const RunResult& r, const std::string& text) {
    return r.err.find(text) != std::string::npos;
}

// A run that must end with exit 2 and `text` among its messages.
void expect_refused(const RunResult& r, const std::string& text) {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(has(r, text)) << "expected: " << text << "\n" << r.err;
}

constexpr const char* kGood = "  output \"+rgba\" \"ct\" \"good.ct\"\n";

TEST(Safe, AbsoluteOutputPathIsRefused) {
    Layout l;
    const std::string abs = (l.elsewhere / "abs.ct").string();
    const RunResult r = l.run(std::string(kGood) + "  output \"+rgba\" \"ct\" \"" + abs + "\"\n");
    expect_refused(r, "s.mi:10:3: error: --safe: output file \"" + abs +
                          "\" is an absolute path (the output folder: " + l.out.string() + ")");
    EXPECT_FALSE(fs::exists(abs));
    EXPECT_FALSE(fs::exists(l.out / "good.ct")) << "nothing is written when any is refused";
}

TEST(Safe, DotDotThatLeavesTheOutputFolderIsRefused) {
    Layout l;
    const RunResult r = l.run("  output \"+rgba\" \"ct\" \"sub/../../x.ct\"\n");
    expect_refused(r,
                   "s.mi:9:3: error: --safe: output file \"sub/../../x.ct\" leaves the "
                   "output folder");
    EXPECT_FALSE(fs::exists(l.dir / "x.ct"));
    EXPECT_FALSE(fs::exists(l.out / "sub")) << "no folder is created for a refused file";
}

TEST(Safe, SymlinkedFolderLeadingOutIsRefused) {
    Layout l;
    fs::create_directory_symlink(l.elsewhere, l.out / "away");
    const RunResult r = l.run("  output \"+rgba\" \"ct\" \"away/new/x.ct\"\n");
    expect_refused(r,
                   "s.mi:9:3: error: --safe: output file \"away/new/x.ct\" leaves the output "
                   "folder through a symbolic link");
    EXPECT_TRUE(fs::is_empty(l.elsewhere));
}

TEST(Safe, SymlinkAsTheFileNameIsRefused) {
    Layout l;
    write_text(l.elsewhere / "target.ct", "keep");
    fs::create_symlink(l.elsewhere / "target.ct", l.out / "link.ct");
    const RunResult r = l.run("  output \"+rgba\" \"ct\" \"link.ct\"\n");
    expect_refused(r, "s.mi:9:3: error: --safe: output file \"link.ct\" is a symbolic link");
    EXPECT_EQ(read_text(l.elsewhere / "target.ct"), "keep");
    EXPECT_TRUE(fs::is_symlink(l.out / "link.ct"));
}

TEST(Safe, OutputFolderIsTheCurrentFolderWithoutOutdir) {
    Layout l;
    write_text(l.scene / "s.mi", plane_scene("  output \"+rgba\" \"ct\" \"../x.ct\"\n"
                                             "  output \"+rgba\" \"ct\" \"in/y.ct\"\n"));
    const std::string fbtrace = shell_quote((binary_dir() / "fbtrace").string());
    const RunResult bad = run("cd " + shell_quote(l.out.string()) + " && " + fbtrace + " " +
                              shell_quote((l.scene / "s.mi").string()) + " --quiet --safe");
    expect_refused(bad,
                   "output file \"../x.ct\" leaves the output folder (the output folder: "
                   "the current folder)");
    EXPECT_FALSE(fs::exists(l.dir / "x.ct"));
}

TEST(Safe, SubfoldersOfTheOutputFolderAreWritten) {
    Layout l;
    fs::create_directories(l.out / "real");
    fs::create_directory_symlink(l.out / "real", l.out / "alias");  // stays inside
    const RunResult r = l.run(
        "  output \"+rgba\" \"ct\" \"images/a.ct\"\n"
        "  output \"+rgba\" \"ct\" \"images/./deep/../b.ct\"\n"
        "  output \"+rgba\" \"ct\" \"alias/c.ct\"\n"
        "  output \"+rgba\" \"ct\" \"d.ct\"\n");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    for (const char* name : {"images/a.ct", "images/b.ct", "real/c.ct", "d.ct"})
        EXPECT_TRUE(fs::exists(l.out / name)) << name;
}

TEST(Safe, OutputPathsWithoutSafeResolveAsBefore) {
    Layout l;
    const std::string abs = (l.elsewhere / "abs.ct").string();
    const RunResult r = l.run(
        "  output \"+rgba\" \"ct\" \"../up.ct\"\n"
        "  output \"+rgba\" \"ct\" \"" +
            abs + "\"\n",
        "");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(l.dir / "up.ct"));
    EXPECT_TRUE(fs::exists(abs));
}

TEST(Safe, IncludeThatLeavesBySlashDotDotIsRefused) {
    Layout l;
    write_text(l.dir / "secret.mi", "options \"x\" end options\n");
    const RunResult r = l.run(kGood, "--safe", "$include \"../secret.mi\"\n");
    expect_refused(r, "s.mi:1:1: error: --safe: include file \"../secret.mi\" (" +
                          (l.dir / "secret.mi").string() +
                          ") is outside the scene's folder and the --include folders");
    EXPECT_TRUE(fs::is_empty(l.out));
}

TEST(Safe, IncludeThroughASymlinkIsRefused) {
    Layout l;
    write_text(l.elsewhere / "x.mi", "options \"x\" end options\n");
    fs::create_directory_symlink(l.elsewhere, l.scene / "lib");
    const RunResult r = l.run(kGood, "--safe", "$include \"lib/x.mi\"\n");
    expect_refused(r, "--safe: include file \"lib/x.mi\" (" + (l.elsewhere / "x.mi").string() +
                          ") is outside");
}

TEST(Safe, IncludeByAbsolutePathOutsideIsRefused) {
    Layout l;
    const std::string abs = (l.elsewhere / "x.mi").string();
    write_text(abs, "options \"x\" end options\n");
    const RunResult r = l.run(kGood, "--safe", "$include \"" + abs + "\"\n");
    expect_refused(r, "s.mi:1:1: error: --safe: include file \"" + abs + "\"");
}

TEST(Safe, IncludesInTheSceneAndIncludeFoldersAreRead) {
    Layout l;
    fs::create_directories(l.scene / "inc");
    write_text(l.scene / "inc" / "a.mi", "$include \"b.mi\"\n");
    write_text(l.scene / "inc" / "b.mi",
               "material \"mb\" \"mib_illum_lambert\" ( \"diffuse\" 1 1 1 ) end material\n");
    write_text(l.elsewhere / "c.mi",
               "material \"mc\" \"mib_illum_lambert\" ( \"diffuse\" 1 1 1 ) end material\n");
    const RunResult r = l.run(kGood, "--safe --include " + shell_quote(l.elsewhere.string()),
                              "$include \"inc/a.mi\"\n$include \"c.mi\"\n");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(l.out / "good.ct"));
    const RunResult without = l.run(kGood, "", "$include \"../elsewhere/c.mi\"\n");
    EXPECT_EQ(without.exit_code, 0) << without.err;
}

// The plane scene with an object read from `file` placed beside the plane.
std::string obj_prefix(const std::string& file) {
    return "object \"mesh\" file \"" + file +
           "\" end object\n"
           "instance \"mesh_i\" \"mesh\" end instance\n";
}

TEST(Safe, ObjFileOutsideIsRefused) {
    Layout l;
    write_text(l.elsewhere / "m.obj", "v 0 0 -4\nv 1 0 -4\nv 0 1 -4\nf 1 2 3\n");
    fs::copy_file(l.elsewhere / "m.obj", l.scene / "m.obj");
    fs::create_directory_symlink(l.elsewhere, l.scene / "meshes");
    for (const std::string& file : std::vector<std::string>{"../elsewhere/m.obj", "meshes/m.obj",
                                                            (l.elsewhere / "m.obj").string()}) {
        const RunResult r = l.run(kGood, "--safe", obj_prefix(file));
        expect_refused(r, "s.mi:1:15: error: --safe: OBJ file \"" + file + "\" (" +
                              (l.elsewhere / "m.obj").string() +
                              ") is outside the scene's folder and the --include folders");
    }
    const RunResult inside = l.run(kGood, "--safe", obj_prefix("m.obj"));
    EXPECT_EQ(inside.exit_code, 0) << inside.err;
    const RunResult without = l.run(kGood, "", obj_prefix("../elsewhere/m.obj"));
    EXPECT_EQ(without.exit_code, 0) << without.err;
}

TEST(Safe, SampleLevelIsLowered) {
    Layout l;
    write_text(l.scene / "s.mi", plane_scene(kGood, "", "  samples 0 5\n"));
    const RunResult r = render(l.scene / "s.mi", l.out, "--safe");
    expect_refused(r,
                   "error: samples: level 5 is more than the limit of level 4 (256 samples "
                   "per pixel) (--safe lowered it from 8)");
}

TEST(Safe, IncludeDepthIsLowered) {
    Layout l;
    auto name = [](int i) { return std::string("f") += std::to_string(i) += ".mi"; };
    for (int i = 0; i < 9; ++i)
        write_text(l.scene / name(i), "$include \"" + name(i + 1) + "\"\n");
    write_text(l.scene / "f9.mi", "\n");
    const RunResult r = l.run(kGood, "--safe", "$include \"f0.mi\"\n");
    expect_refused(r, "error: includes nested deeper than 8 levels (--safe lowered it from 32)");
    EXPECT_EQ(l.run(kGood, "", "$include \"f0.mi\"\n").exit_code, 0);
}

// The plane scene's root instgroup held through `depth` - 1 more instgroups.
std::string nested_root(int depth) {
    std::string s = plane_scene(kGood);
    std::string groups;
    for (int g = 1; g < depth; ++g)
        groups += "instance \"n" + std::to_string(g) + "\" \"" +
                  (g == 1 ? std::string("root") : "top" + std::to_string(g - 1)) +
                  "\" end instance\ninstgroup \"top" + std::to_string(g) + "\" \"n" +
                  std::to_string(g) + "\" end instgroup\n";
    const std::string render = "render \"root\"";
    s.replace(s.find(render), render.size(),
              groups + "render \"top" + std::to_string(depth - 1) + "\"");
    return s;
}

TEST(Safe, InstgroupDepthIsLowered) {
    Layout l;
    write_text(l.scene / "s.mi", nested_root(17));
    const RunResult r = render(l.scene / "s.mi", l.out, "--safe");
    expect_refused(r,
                   "error: instgroup \"root\" is nested 17 levels deep, more than the limit "
                   "of 16 (--safe lowered it from 64)");
    EXPECT_EQ(render(l.scene / "s.mi", l.out, "").exit_code, 0);
    write_text(l.scene / "s.mi", nested_root(16));
    EXPECT_EQ(render(l.scene / "s.mi", l.out, "--safe").exit_code, 0);
}

TEST(Safe, PolygonSizeIsLowered) {
    Layout l;
    std::string group = "object \"big\" group\n";
    const int n = 10001;
    for (int i = 0; i < n; ++i)
        group += std::to_string(i % 2) + " " + std::to_string(i) + " -6\n";
    for (int i = 0; i < n; ++i)
        group += "v " + std::to_string(i) + "\n";
    group += "c";
    for (int i = 0; i < n; ++i) {
        group += ' ';
        group += std::to_string(i);
    }
    group += "\nend group end object\n";
    const RunResult r = l.run(kGood, "--safe", group);
    expect_refused(r,
                   "error: a polygon of 10001 vertices (its holes' included) is more than "
                   "the limit of 10000 (--safe lowered it from 1000000)");
}

TEST(Safe, ObjSizeIsLoweredAndCheckedBeforeReading) {
    Layout l;
    {
        // Sparse: 300 MiB on paper, nothing on disk; a reader would take it for blank lines.
        std::ofstream f(l.scene / "huge.obj");
        f << "v 0 0 0\n";
    }
    fs::resize_file(l.scene / "huge.obj", std::uintmax_t(300) << 20);
    const RunResult r = l.run(kGood, "--safe", obj_prefix("huge.obj"));
    expect_refused(r, "s.mi:1:15: error: OBJ file \"" + (l.scene / "huge.obj").string() +
                          "\" is 300.0 MiB, more than the limit of 256.0 MiB (--safe lowered "
                          "it)");
}

TEST(Safe, MemoryIsLowered) {
    Layout l;
    write_text(l.scene / "s.mi", plane_scene(kGood));
    // 20000 x 15000 rgba at 16 bytes a pixel: 4.5 GiB, over --safe's 2 GiB.
    const RunResult r = render(l.scene / "s.mi", l.out, "--safe --resolution 20000 15000");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    // --safe's 2 GiB, or less where the machine has less.
    const render::Limits safe = render::Limits::for_run(true, std::nullopt);
    EXPECT_LE(safe.memory, std::uint64_t(2) << 30);
    EXPECT_TRUE(has(r, "more than the " + render::readable_bytes(safe.memory) + " available (" +
                           safe.memory_source + ")"))
        << r.err;
    const RunResult given = render(l.scene / "s.mi", l.out, "--safe --resolution 2000 2000 --max-memory 1M");
    EXPECT_EQ(given.exit_code, 2) << given.err;
    EXPECT_TRUE(has(given, "more than the 1.0 MiB available (--max-memory)")) << given.err;
}

}  // namespace
}  // namespace fbtrace::test
