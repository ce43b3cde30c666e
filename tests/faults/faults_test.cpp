// Faults lose nothing (issue 14; docs/reliability.md, "Faults"): fbtrace killed at fault points
// spread over rendering and writing, a full disk, a folder that turns read-only between
// statements, and two processes writing the same names. After each, every file under a final
// name is a complete clean run's file or the earlier one, and no temporary is left behind for
// long.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/mount.h>
#include <unistd.h>

#include <algorithm>
#include <set>

#include "output/byte_sink.h"
#include "tests/e2e/e2e_support.h"
#include "tests/faults/fault_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;
using test::Bytes;
using test::Child;
using test::Ended;
using test::Files;
using test::TracePoint;

// Several formats, two through OpenImageIO (last: a kill before them spares loading it); at
// 1280x720 a.ct is 15 MB, written in 1 MB blocks.
const char* kOutputs =
    "  output \"rgba_fp\" \"ct\" \"a.ct\"\n"
    "  output \"rgba_16\" \"rla\" \"b.rla\"\n"
    "  output \"z\" \"zt\" \"c.zt\"\n"
    "  output \"rgba_fp\" \"exr\" \"d.exr\"\n"
    "  output \"rgba_16\" \"tif\" \"e.tif\"\n";
const std::vector<std::string> kFiles = {"a.ct", "b.rla", "c.zt", "d.exr", "e.tif"};
const int kWidth = 1280;
const int kHeight = 720;

// The scene `name` in `dir`, rendering kOutputs at `w`×`h` in diffuse `color`.
fs::path write_scene(const test::TempDir& dir, const std::string& name, int w, int h,
                     const std::string& color = "0.5 0.6 0.7",
                     const std::string& outputs = kOutputs) {
    test::write_text(dir / name, test::fault_scene(outputs, w, h, color));
    return dir / name;
}

std::vector<std::string> render_args(const fs::path& scene, const fs::path& out,
                                     bool one_thread = true) {
    std::vector<std::string> args = {scene.string(), "--outdir", out.string()};
    if (one_thread) args.insert(args.end(), {"--threads", "1"});
    return args;
}

// A clean run's files, each read back with fbtrace's own reader.
Files clean_files(const fs::path& scene, const fs::path& out) {
    const Ended e = test::run_fbtrace({render_args(scene, out, false)});
    EXPECT_EQ(e.exit_code, 0) << e.err;
    for (const auto& entry : fs::directory_iterator(out))
        test::read_image(entry.path());
    return test::read_files(out);
}

std::string describe(const TracePoint& p) {
    return p.stage + ":" + std::to_string(p.n) +
           (p.file.empty() ? "" : " " + p.step + " " + p.file);
}

// The points to kill at: the first, middle and last tile, every conversion, and for each file
// a block in the middle of its writing and the moment after its rename; for the files fbtrace
// writes itself also the moments after creating the temporary and before renaming it (the
// same ByteSink steps for the OpenImageIO formats, whose runs cost the module's loading).
std::vector<std::size_t> kill_points(const std::vector<TracePoint>& trace) {
    std::vector<std::size_t> tiles, picked;
    for (std::size_t i = 0; i < trace.size(); ++i) {
        if (trace[i].stage == "tile") tiles.push_back(i);
        if (trace[i].stage == "convert") picked.push_back(i);
    }
    if (!tiles.empty())
        picked.insert(picked.end(), {tiles.front(), tiles[tiles.size() / 2], tiles.back()});
    for (const std::string& f : kFiles) {
        std::vector<std::size_t> wrote;
        for (std::size_t i = 0; i < trace.size(); ++i) {
            if (trace[i].file != f) continue;
            const std::string& step = trace[i].step;
            const bool own = f != "d.exr" && f != "e.tif";
            if (step == "wrote") wrote.push_back(i);
            if (step == "renamed" || (own && (step == "created" || step == "closed")))
                picked.push_back(i);
        }
        if (!wrote.empty()) picked.push_back(wrote[wrote.size() / 2]);
    }
    std::sort(picked.begin(), picked.end());
    return picked;
}

// The files an earlier render left, one line of text each, in `dir`.
Files earlier_files(const fs::path& dir) {
    fs::create_directories(dir);
    for (const std::string& f : kFiles)
        test::write_text(dir / f, "an earlier " + f + "\n");
    return test::read_files(dir);
}

// A folder holding the earlier files; hard links, so that a writer that changed a file in place
// instead of replacing it would change the originals too.
void seed(const fs::path& from, const fs::path& to) {
    fs::create_directories(to);
    for (const std::string& f : kFiles)
        fs::create_hard_link(from / f, to / f);
}

// After a kill at trace point `at`: the files renamed before it are the new run's, every other
// is the earlier render's, and only the file being written has a temporary.
void expect_after_kill(const fs::path& out, const std::vector<TracePoint>& trace, std::size_t at,
                       const Files& fresh, const Files& old) {
    const Files now = test::read_files(out);
    for (const std::string& f : kFiles) {
        bool renamed = false;
        for (std::size_t i = 0; i <= at; ++i)
            renamed = renamed || (trace[i].file == f && trace[i].step == "renamed");
        ASSERT_TRUE(now.count(f)) << f;
        EXPECT_TRUE(now.at(f) == (renamed ? fresh : old).at(f))
            << f << " is not the " << (renamed ? "new" : "earlier") << " file";
    }
    const std::vector<std::string> temps = test::temporaries(out);
    const TracePoint& p = trace[at];
    const bool open = p.step == "created" || p.step == "wrote" || p.step == "closed";
    ASSERT_EQ(temps.size(), open ? 1u : 0u) << temps.size() << " temporaries";
    if (open) {
        EXPECT_TRUE(temps[0].starts_with("." + p.file + ".tmp.")) << temps[0];
    }
}

TEST(Faults, KilledAtTwentyPointsLeavesNoPartialFileAndTheNextRunRemovesItsTemporaries) {
    test::TempDir dir;
    const fs::path scene = write_scene(dir, "s.mi", kWidth, kHeight);
    const Files old = earlier_files(dir / "old");
    // --threads 1: the points come in the same order every run, so a point names one moment.
    // The traced run's files are the clean ones.
    const Ended traced = test::run_fbtrace({render_args(scene, dir / "traced"), "trace"});
    ASSERT_EQ(traced.exit_code, 0) << traced.err;
    for (const auto& entry : fs::directory_iterator(dir / "traced"))
        test::read_image(entry.path());
    const Files fresh = test::read_files(dir / "traced");
    ASSERT_EQ(fresh.size(), kFiles.size());
    const std::vector<TracePoint> trace = test::trace_points(traced.err);
    const std::vector<std::size_t> points = kill_points(trace);
    ASSERT_GE(points.size(), 20u);
    const fs::path leftovers = dir / "leftovers";  // every kill's temporaries, gathered
    fs::create_directories(leftovers);
    for (const std::size_t at : points) {
        const TracePoint& p = trace[at];
        SCOPED_TRACE("killed at " + describe(p));
        const fs::path out = dir / "kill";
        seed(dir / "old", out);
        const Ended e = test::run_fbtrace(
            {render_args(scene, out), "kill:" + p.stage + ":" + std::to_string(p.n)});
        ASSERT_EQ(e.signal, SIGKILL) << "exit " << e.exit_code << "\n" << e.err;
        expect_after_kill(out, trace, at, fresh, old);
        for (const std::string& t : test::temporaries(out))
            fs::rename(out / t, leftovers / t);
        fs::remove_all(out);
    }
    // The dead writers' temporaries are the next writer's to remove; the files come out whole.
    ASSERT_GE(test::temporaries(leftovers).size(), 10u);
    seed(dir / "old", leftovers);
    const Ended next = test::run_fbtrace({render_args(scene, leftovers, false)});
    EXPECT_EQ(next.exit_code, 0) << next.err;
    EXPECT_TRUE(test::read_files(leftovers) == fresh);
    EXPECT_EQ(test::temporaries(leftovers), std::vector<std::string>{});
    // Killed while files are written in parallel: each file is the new or the earlier one.
    for (const long n : {3, 14}) {
        SCOPED_TRACE("two threads, killed at write:" + std::to_string(n));
        const fs::path out = dir / "parallel";
        seed(dir / "old", out);
        const Ended e =
            test::run_fbtrace({render_args(scene, out, false), "kill:write:" + std::to_string(n)});
        ASSERT_EQ(e.signal, SIGKILL) << e.err;
        const Files now = test::read_files(out);
        for (const std::string& f : kFiles)
            EXPECT_TRUE(now.at(f) == fresh.at(f) || now.at(f) == old.at(f)) << f;
        fs::remove_all(out);
    }
}

TEST(Faults, TheNextWriterRemovesOnlyTemporariesOfDeadWriters) {
    test::TempDir dir;
    const fs::path scene =
        write_scene(dir, "s.mi", 32, 18, "0.5 0.6 0.7", "  output \"rgba\" \"ct\" \"a.ct\"\n");
    fs::create_directories(dir / "out");
    // A pid that is free: a child that has been reaped.
    const pid_t dead = fork();
    if (dead == 0) _exit(0);
    waitpid(dead, nullptr, 0);
    const std::string d = std::to_string(dead);
    const std::string live = std::to_string(getpid());
    const std::vector<std::string> stale = {".a.ct.tmp." + d + ".Ab3dEf"};
    const std::vector<std::string> kept = {
        ".a.ct.tmp." + live + ".Ab3dEf",  // a live writer (this test)
        ".a.ct.tmp." + d + ".locked",     // a writer holding its lock (another PID namespace)
        ".b.ct.tmp." + d + ".Ab3dEf",     // another target's: its own writer's to remove
        ".a.ct.tmp.Ab3dEf",               // not named by our writer
        "a.ct.tmp." + d + ".Ab3dEf"};     // not a temporary of ours
    for (const auto& names : {stale, kept})
        for (const std::string& n : names)
            test::write_text(dir / "out" / n, "partial");
    const int lock = open((dir / "out" / kept[1]).c_str(), O_RDONLY | O_CLOEXEC);
    ASSERT_EQ(flock(lock, LOCK_EX), 0);
    const Ended e = test::run_fbtrace({render_args(scene, dir / "out")});
    close(lock);
    EXPECT_EQ(e.exit_code, 0) << e.err;
    for (const std::string& n : stale)
        EXPECT_FALSE(fs::exists(dir / "out" / n)) << n;
    for (const std::string& n : kept)
        EXPECT_TRUE(fs::exists(dir / "out" / n)) << n;
    test::read_image(dir / "out" / "a.ct");
}

// In one process each folder is read once, when its first file opens; the list it found still
// serves every later target in that folder.
TEST(Faults, OneReadOfAFolderServesEveryTargetInIt) {
    test::TempDir dir;
    const pid_t dead = fork();
    if (dead == 0) _exit(0);
    waitpid(dead, nullptr, 0);
    const std::string d = std::to_string(dead);
    for (const char* leaf : {"a.ct", "b.ct"})
        test::write_text(dir / (std::string(".") + leaf + ".tmp." + d + ".Ab3dEf"), "partial");
    output::ByteSink a;
    ASSERT_TRUE(a.open_file(dir / "a.ct")) << a.error();
    EXPECT_FALSE(fs::exists(dir / (".a.ct.tmp." + d + ".Ab3dEf")));
    EXPECT_TRUE(fs::exists(dir / (".b.ct.tmp." + d + ".Ab3dEf")));  // b.ct's writer's to remove
    // Left after the folder was read: the next process removes it.
    test::write_text(dir / (".c.ct.tmp." + d + ".Ab3dEf"), "partial");
    output::ByteSink b;
    output::ByteSink c;
    ASSERT_TRUE(b.open_file(dir / "b.ct")) << b.error();
    ASSERT_TRUE(c.open_file(dir / "c.ct")) << c.error();
    EXPECT_FALSE(fs::exists(dir / (".b.ct.tmp." + d + ".Ab3dEf")));
    EXPECT_TRUE(fs::exists(dir / (".c.ct.tmp." + d + ".Ab3dEf")));
    for (output::ByteSink* s : {&a, &b, &c}) {
        s->put_u8(1);
        EXPECT_TRUE(s->commit()) << s->error();
    }
}

// The messages of the statements that could not write, and the files left in `out`.
void expect_failed_statements(const Ended& e, const std::vector<int>& lines,
                              const std::string& reason) {
    EXPECT_EQ(e.exit_code, 1) << e.err;
    for (const int line : lines)
        EXPECT_NE(e.err.find("s.mi:" + std::to_string(line) + ":3: error: "), std::string::npos)
            << "line " << line << "\n"
            << e.err;
    EXPECT_NE(e.err.find(reason), std::string::npos) << e.err;
}

TEST(Faults, AFileSizeLimitFailsTheStatementsThatPassItAndKeepsEveryOtherFile) {
    test::TempDir dir;
    const fs::path scene = write_scene(dir, "s.mi", kWidth, kHeight);
    const Files fresh = clean_files(scene, dir / "fresh");
    const Files old = earlier_files(dir / "old");
    seed(dir / "old", dir / "out");
    // 1 MB: b.rla and d.exr fit, a.ct, c.zt and e.tif (lines 9, 11, 13) do not.
    Child child{render_args(scene, dir / "out", false)};
    child.file_size = 1 << 20;
    const Ended e = test::run_fbtrace(child);
    expect_failed_statements(e, {9, 11, 13}, "a.ct: cannot write");
    EXPECT_NE(e.err.find("e.tif: cannot write"), std::string::npos) << e.err;
    EXPECT_NE(e.err.find("File too large"), std::string::npos) << e.err;
    const Files now = test::read_files(dir / "out");
    for (const std::string& f : kFiles) {
        const bool fits = fresh.at(f).size() <= (1u << 20);
        EXPECT_TRUE(now.at(f) == (fits ? fresh : old).at(f)) << f;
    }
    EXPECT_EQ(test::temporaries(dir / "out"), std::vector<std::string>{});
}

// A private mount namespace for this test process and its children: mounts made in it vanish
// with the process. False if this system does not allow one (no CAP_SYS_ADMIN): the test then
// skips, saying why, and fails under FBTRACE_REQUIRE_ALL=1 (CI).
bool private_mounts(std::string& why) {
    if (unshare(CLONE_NEWNS) != 0 ||
        mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) {
        why = std::string("no private mount namespace here (unshare/mount: ") +
              std::strerror(errno) + "); the RLIMIT_FSIZE and permission variants cover this";
        return false;
    }
    return true;
}

// Unmounts on the way out, before the folder under the mount is removed.
struct Unmount {
    fs::path at;
    ~Unmount() { umount2(at.c_str(), MNT_DETACH); }
};

TEST(Faults, AFullTmpfsFailsTheStatementsThatDoNotFitAndKeepsTheOthers) {
    std::string why;
    if (!private_mounts(why)) FB_MISSING(why);
    test::TempDir dir;
    const fs::path scene = write_scene(dir, "s.mi", kWidth, kHeight);
    const Files fresh = clean_files(scene, dir / "fresh");
    fs::create_directories(dir / "disk");
    ASSERT_EQ(mount("tmpfs", (dir / "disk").c_str(), "tmpfs", 0, "size=1m"), 0)
        << std::strerror(errno);
    const Unmount unmount{dir / "disk"};
    // b.rla and d.exr fit in 1 MB, the others do not (a failed file's temporary goes, and its
    // space with it).
    const Ended e = test::run_fbtrace({render_args(scene, dir / "disk")});
    expect_failed_statements(e, {9, 11, 13}, "No space left on device");
    const Files now = test::read_files(dir / "disk");
    EXPECT_TRUE(now.at("b.rla") == fresh.at("b.rla"));
    EXPECT_TRUE(now.at("d.exr") == fresh.at("d.exr"));
    EXPECT_EQ(now.size(), 2u);
    EXPECT_EQ(test::temporaries(dir / "disk"), std::vector<std::string>{});
}

// a.ct, then a shader (so that a.ct is written before anything after it starts), then b.rla
// (line 11) and c.zt (line 12).
const char* kAcrossAShader =
    "  output \"rgba_fp\" \"ct\" \"a.ct\"\n"
    "  output \"+rgba\" \"exposure_gamma\" ( \"exposure\" 1 )\n"
    "  output \"rgba_16\" \"rla\" \"b.rla\"\n"
    "  output \"z\" \"zt\" \"c.zt\"\n";

// Renders kAcrossAShader into `out`, running `lock` once a.ct is renamed, and checks that the
// later statements fail by name while a.ct is whole and b.rla untouched.
void expect_read_only_after_first_file(const test::TempDir& dir, const fs::path& out,
                                       bool lose_dac_override, const std::function<void()>& lock,
                                       const std::string& reason) {
    const fs::path scene = write_scene(dir, "s.mi", 640, 360, "0.5 0.6 0.7", kAcrossAShader);
    const Files fresh = clean_files(scene, dir / "fresh");
    const Ended traced = test::run_fbtrace({render_args(scene, dir / "traced"), "trace"});
    long renamed = 0;
    for (const TracePoint& p : test::trace_points(traced.err))
        if (p.file == "a.ct" && p.step == "renamed") renamed = p.n;
    ASSERT_GT(renamed, 0) << traced.err;
    test::write_text(out / "b.rla", "an earlier b.rla");
    Child child{render_args(scene, out, false), "stop:write:" + std::to_string(renamed)};
    child.lose_dac_override = lose_dac_override;
    const Ended e = test::run_fbtrace(child, lock);
    if (e.exit_code == 120) FB_MISSING("a way to make a folder read-only to root: " << e.err);
    expect_failed_statements(e, {11, 12}, reason);
    EXPECT_NE(e.err.find("b.rla: cannot create a temporary file"), std::string::npos) << e.err;
    EXPECT_NE(e.err.find("c.zt: cannot create a temporary file"), std::string::npos) << e.err;
    const Files now = test::read_files(out);
    EXPECT_TRUE(now.at("a.ct") == fresh.at("a.ct"));
    EXPECT_EQ(test::read_text(out / "b.rla"), "an earlier b.rla");
    EXPECT_FALSE(now.count("c.zt"));
    EXPECT_EQ(test::temporaries(out), std::vector<std::string>{});
}

TEST(Faults, AFolderMadeReadOnlyBetweenStatementsFailsTheLaterOnesByName) {
    test::TempDir dir;
    const fs::path out = dir / "out";
    fs::create_directories(out);
    // Root passes permission checks through CAP_DAC_OVERRIDE: fbtrace runs without it.
    expect_read_only_after_first_file(
        dir, out, test::running_as_root(),
        [&] { fs::permissions(out, fs::perms::owner_read | fs::perms::owner_exec); },
        "Permission denied");
}

TEST(Faults, AFolderRemountedReadOnlyBetweenStatementsFailsTheLaterOnesByName) {
    std::string why;
    if (!private_mounts(why)) FB_MISSING(why);
    test::TempDir dir;
    const fs::path out = dir / "out";
    fs::create_directories(out);
    ASSERT_EQ(mount(out.c_str(), out.c_str(), nullptr, MS_BIND, nullptr), 0)
        << std::strerror(errno);
    const Unmount unmount{out};
    expect_read_only_after_first_file(
        dir, out, false,
        [&] {
            ASSERT_EQ(
                mount(nullptr, out.c_str(), nullptr, MS_REMOUNT | MS_BIND | MS_RDONLY, nullptr), 0)
                << std::strerror(errno);
        },
        "Read-only file system");
}

TEST(Faults, TwoProcessesWritingTheSameNamesLeaveOneWholeFileEach) {
    test::TempDir dir;
    // The formats fbtrace writes itself: the sink is the same for every format.
    const char* outputs =
        "  output \"rgba_fp\" \"ct\" \"a.ct\"\n"
        "  output \"rgba_16\" \"rla\" \"b.rla\"\n"
        "  output \"z\" \"zt\" \"c.zt\"\n";
    const fs::path a = write_scene(dir, "a.mi", 960, 540, "0.5 0.6 0.7", outputs);
    const fs::path b = write_scene(dir, "b.mi", 960, 540, "0.9 0.2 0.1", outputs);
    const Files fa = clean_files(a, dir / "fa");
    const Files fb = clean_files(b, dir / "fb");
    const fs::path out = dir / "out";
    for (int round = 0; round < 10; ++round) {
        // Odd rounds: two scenes writing the same names with different pictures.
        const fs::path second = round % 2 ? b : a;
        SCOPED_TRACE("round " + std::to_string(round));
        // Both stop once their first temporary exists and go on together, so that their writes
        // overlap however the system schedules their start.
        test::Running p({render_args(a, out, false), "stop:write:1"});
        test::Running q({render_args(second, out, false), "stop:write:1"});
        ASSERT_TRUE(p.wait_stopped());
        ASSERT_TRUE(q.wait_stopped());
        p.resume();
        q.resume();
        const Ended ep = p.wait();
        const Ended eq = q.wait();
        EXPECT_EQ(ep.exit_code, 0) << ep.err;
        EXPECT_EQ(eq.exit_code, 0) << eq.err;
        const Files now = test::read_files(out);
        ASSERT_EQ(now.size(), 3u);
        for (const char* f : {"a.ct", "b.rla", "c.zt"}) {
            ASSERT_TRUE(now.count(f)) << f;
            EXPECT_TRUE(now.at(f) == fa.at(f) || (round % 2 && now.at(f) == fb.at(f))) << f;
        }
        EXPECT_EQ(test::temporaries(out), std::vector<std::string>{});
    }
}

}  // namespace
}  // namespace fbtrace
