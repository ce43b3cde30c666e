// End-to-end tests of the parallel output stage through build/fbtrace: the files, the messages
// and the exit code are those of statements run one after another, whatever --threads is —
// with shaders between writes, statements sharing a conversion, statements writing the same
// file and failing statements between good ones.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "tests/e2e/e2e_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;
using test::plane_scene;

// Large enough that every conversion splits into several row blocks.
const char* kSize = "--resolution 300 200";

// Every file of `dir` (no folders) by name, with its bytes.
std::map<std::string, std::vector<std::uint8_t>> files_of(const fs::path& dir) {
    std::map<std::string, std::vector<std::uint8_t>> files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file()) files[e.path().filename().string()] = test::read_bytes(e.path());
    return files;
}

struct Rendered {
    test::RunResult result;
    std::map<std::string, std::vector<std::uint8_t>> files;
};

// Renders `outputs` into a fresh folder `name` of `dir` with `threads` threads (folders in
// `blocked` made first, so statements naming them fail when they commit).
Rendered render_with(const test::TempDir& dir, const std::string& name, const std::string& outputs,
                     int threads, const std::vector<std::string>& blocked = {}) {
    const fs::path out = dir / name;
    fs::create_directories(out);
    for (const std::string& b : blocked)
        fs::create_directories(out / b);
    test::write_text(dir / (name + ".mi"), plane_scene(outputs));
    Rendered run;
    // Not --quiet: the "wrote" lines are part of what must come out in order.
    run.result = test::run(test::shell_quote((test::binary_dir() / "fbtrace").string()) + " " +
                           test::shell_quote((dir / (name + ".mi")).string()) + " --outdir " +
                           test::shell_quote(out.string()) + " --threads " +
                           std::to_string(threads) + " " + kSize);
    run.files = files_of(out);
    return run;
}

// stderr with the folder name and the timing line taken out.
std::string messages(const Rendered& run, const test::TempDir& dir, const std::string& name) {
    std::string text = run.result.err;
    const std::string folder = (dir / name).string();
    for (std::size_t at = text.find(folder); at != std::string::npos; at = text.find(folder))
        text.replace(at, folder.size(), "OUT");
    const std::string scene = (dir / (name + ".mi")).string();
    for (std::size_t at = text.find(scene); at != std::string::npos; at = text.find(scene))
        text.replace(at, scene.size(), "SCENE");
    // Temporary files are named by the writer's pid and six random characters.
    for (std::size_t at = text.find(".tmp."); at != std::string::npos;
         at = text.find(".tmp.", at + 1)) {
        const std::size_t dot = text.find('.', at + 5);
        if (dot != std::string::npos) text.replace(at + 5, dot + 7 - (at + 5), "PID.XXXXXX");
    }
    // The per-frame line carries times.
    const std::size_t line = text.find("samples/pixel");
    if (line != std::string::npos) {
        const std::size_t start = text.rfind('\n', line);
        const std::size_t end = text.find('\n', line);
        text.erase(start == std::string::npos ? 0 : start, end - start);
    }
    return text;
}

// A mix of formats and types, two statements sharing one conversion, a multi-type file, a
// field, a shader between writes and statements after it.
const char* kMixed =
    "  output \"+rgba\" \"ct\" \"a.ct\"\n"
    "  output \"rgba_16\" \"ct\" \"a16.ct\"\n"
    "  output \"+rgba\" \"ct\" \"a_again.ct\"\n"
    "  output \"rgbe\" \"ht\" \"a.ht\"\n"
    "  output \"z\" \"zt\" \"z.zt\"\n"
    "  output \"z\" even \"zt\" \"even.zt\"\n"
    "  output \"n\" \"nt\" \"n.nt\"\n"
    "  output \"tag\" \"tt\" \"tag.tt\"\n"
    "  output \"a\" \"st\" \"a.st\"\n"
    "  output \"+rgba\" \"rla\" \"a.rla\"\n"
    "  output \"+rgba\" \"null\" \"nothing\"\n"
    "  output \"fb1\" \"ct\" \"fb1.ct\"\n"
    "  output \"+rgba\" \"exposure_gamma\" ( \"exposure\" 2 )\n"
    "  output \"+rgba\" \"ct\" \"after.ct\"\n"
    "  output \"rgba_16\" \"ct\" \"after16.ct\"\n"
    "  output \"z\" \"zt\" \"z_after.zt\"\n";

TEST(ParallelOutput, OneAndTwoThreadsWriteTheSameFilesAndMessages) {
    test::TempDir dir;
    const Rendered one = render_with(dir, "one", kMixed, 1);
    const Rendered two = render_with(dir, "two", kMixed, 2);
    ASSERT_EQ(one.result.exit_code, 0) << one.result.err;
    ASSERT_EQ(two.result.exit_code, 0) << two.result.err;
    EXPECT_EQ(one.files.size(), 14u);
    EXPECT_EQ(one.files, two.files);
    EXPECT_EQ(messages(one, dir, "one"), messages(two, dir, "two"));
    // The shared conversion gives both statements the same file; the shader changed rgba for
    // the statements after it only.
    EXPECT_EQ(one.files.at("a.ct"), one.files.at("a_again.ct"));
    EXPECT_NE(one.files.at("a.ct"), one.files.at("after.ct"));
    EXPECT_EQ(one.files.at("z.zt"), one.files.at("z_after.zt"));
}

TEST(ParallelOutput, TheWroteLinesFollowTheStatements) {
    test::TempDir dir;
    const Rendered two = render_with(dir, "two", kMixed, 2);
    ASSERT_EQ(two.result.exit_code, 0) << two.result.err;
    std::size_t at = 0;
    for (const char* name :
         {"a.ct", "a16.ct", "a_again.ct", "a.ht", "z.zt", "even.zt", "n.nt", "tag.tt", "a.st",
          "a.rla", "fb1.ct", "after.ct", "after16.ct", "z_after.zt"}) {
        std::string line = "/";  // built in steps: GCC 12 warns falsely on a + chain here
        line += name;
        line += '\n';
        const std::size_t next = two.result.err.find(line, at);
        ASSERT_NE(next, std::string::npos) << name << " after " << at << ":\n" << two.result.err;
        at = next;
    }
}

TEST(ParallelOutput, StatementsWritingOneFileKeepTheirOrderAndTheLastWins) {
    test::TempDir dir;
    const std::string outputs =
        "  output \"+rgba\" \"ct\" \"same\"\n"
        "  output \"z\" \"zt\" \"z.zt\"\n"
        "  output \"z\" \"zt\" \"same\"\n"
        "  output \"n\" \"nt\" \"./sub/../same\"\n"
        "  output \"tag\" \"tt\" \"tag.tt\"\n";
    for (int threads : {1, 2}) {
        const std::string name = threads == 1 ? "one" : "two";
        const Rendered run = render_with(dir, name, outputs, threads, {"sub"});
        ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
        const Rendered alone =
            render_with(dir, name + "alone", "  output \"n\" \"nt\" \"n.nt\"\n", threads);
        // The last statement naming the file wrote it, whatever its spelling.
        EXPECT_EQ(run.files.at("same"), alone.files.at("n.nt")) << threads;
        // Every statement reports its file, in statement order.
        const std::string& err = run.result.err;
        const std::size_t first = err.find("wrote ");
        ASSERT_NE(first, std::string::npos) << err;
        EXPECT_LT(err.find("/same\n"), err.find("/z.zt\n")) << err;
        EXPECT_LT(err.find("/z.zt\n"), err.find("/same\n", err.find("/z.zt\n"))) << err;
        EXPECT_LT(err.find("/sub/../same\n"), err.find("/tag.tt\n")) << err;
    }
}

TEST(ParallelOutput, AFailingStatementLeavesTheOthersAsInOrder) {
    test::TempDir dir;
    // "busy" and "late" are folders: renaming a file onto them fails when the statement
    // commits, after the render.
    const std::string outputs =
        "  output \"+rgba\" \"ct\" \"first.ct\"\n"
        "  output \"+rgba\" \"ct\" \"busy\"\n"
        "  output \"z\" \"zt\" \"second.zt\"\n"
        "  output \"+rgba\" \"exposure_gamma\" ( \"exposure\" 2 )\n"
        "  output \"z\" \"zt\" \"late\"\n"
        "  output \"+rgba\" \"ct\" \"third.ct\"\n"
        "  output \"+rgba\" \"ct\" \"first.ct\"\n"
        "  output \"z\" \"zt\" \"second.zt\"\n"
        "  output \"n\" \"nt\" \"busy\"\n";
    const Rendered one = render_with(dir, "one", outputs, 1, {"busy", "late"});
    const Rendered two = render_with(dir, "two", outputs, 2, {"busy", "late"});
    for (const Rendered* run : {&one, &two}) {
        EXPECT_EQ(run->result.exit_code, 1) << run->result.err;
        EXPECT_EQ(run->files.size(), 3u) << run->result.err;
        const std::string& err = run->result.err;
        // The errors name their statements' lines (the camera block's outputs start on line 9),
        // in statement order.
        const std::size_t busy = err.find(".mi:10:");
        const std::size_t late = err.find(".mi:13:");
        const std::size_t busy_again = err.find(".mi:17:");
        ASSERT_NE(busy, std::string::npos) << err;
        ASSERT_NE(late, std::string::npos) << err;
        ASSERT_NE(busy_again, std::string::npos) << err;
        EXPECT_LT(busy, late);
        EXPECT_LT(late, busy_again);
        EXPECT_NE(err.find("some output failed"), std::string::npos) << err;
    }
    EXPECT_EQ(one.files, two.files);
    EXPECT_EQ(messages(one, dir, "one"), messages(two, dir, "two"));
    // first.ct was written again after the shader: it holds the brighter image of third.ct.
    EXPECT_EQ(one.files.at("first.ct"), one.files.at("third.ct"));
}

}  // namespace
}  // namespace fbtrace
