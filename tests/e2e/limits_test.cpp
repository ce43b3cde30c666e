// Limits before allocation (docs/security.md): a frame that needs more memory than the machine
// or --max-memory offers is refused before rendering, with both figures; the last resort
// against an exhausted memory is a message, not an abort.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "tests/e2e/e2e_support.h"

namespace fbtrace::test {
namespace {

namespace fs = std::filesystem;

// The plane scene at `resolution`, writing every main buffer in both modes and a user buffer.
std::string every_buffer_scene(const std::string& resolution) {
    std::string s = plane_scene(
        "  output \"+rgba,+z,+n,+m,+tag,coverage,fb1\" \"exr\" \"all.exr\"\n"
        "  output \"-rgba,-z,-n,-m,-tag\" \"exr\" \"last.exr\"\n"
        "  output \"+rgba\" \"ct\" \"a.ct\"\n");
    const std::string small = "resolution 16 12";
    s.replace(s.find(small), small.size(), "resolution " + resolution);
    return s;
}

// The figure after `before` in `text` in GiB ("needs 68.7 GiB" -> 68.7); -1 if absent.
double gib_after(const std::string& text, const std::string& before) {
    const std::size_t at = text.find(before);
    if (at == std::string::npos) return -1;
    char* end = nullptr;
    const double v = std::strtod(text.c_str() + at + before.size(), &end);
    return std::string(end).rfind(" GiB", 0) == 0 ? v : -1;
}

bool empty_folder(const fs::path& dir) {
    return !fs::exists(dir) || fs::is_empty(dir);
}

TEST(Limits, HugeResolutionWithEveryBufferIsRefusedBeforeAllocating) {
    TempDir dir;
    write_text(dir / "s.mi", every_buffer_scene("65535 65535"));
    const auto start = std::chrono::steady_clock::now();
    const RunResult r = render(dir / "s.mi", dir / "out");
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(r.exit_code, 2) << r.err;
    // Located at the camera's resolution, both figures given.
    EXPECT_NE(r.err.find("s.mi:12:39: error: the frame needs "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("error: the frame needs "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(" for 65535 x 65535 pixels of 12 buffers and "), std::string::npos)
        << r.err;
    // Both modes of rgba (4 components), z, n (3), m (3), tag, coverage and fb1 (rgba_fp):
    // 29 floats a pixel, 65535^2 x 116 bytes = 464.0 GiB before the sample blocks.
    EXPECT_GE(gib_after(r.err, "the frame needs "), 464.0) << r.err;
    EXPECT_GT(gib_after(r.err, "more than the "), 0.0) << r.err;
    EXPECT_NE(r.err.find(" available ("), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("lower the resolution, or pass --max-memory"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
    EXPECT_LT(seconds, 10.0) << "the check must come before any allocation";
    EXPECT_TRUE(empty_folder(dir / "out"));
}

// The small every-buffer scene rendered with `extra` must end with exit 2, `text` among its
// messages, and nothing in the output folder.
void expect_refused(const std::string& extra, const std::string& text) {
    TempDir dir;
    write_text(dir / "s.mi", every_buffer_scene("16 12"));
    const RunResult r = render(dir / "s.mi", dir / "out", extra);
    EXPECT_EQ(r.exit_code, 2) << extra << "\n" << r.err;
    EXPECT_NE(r.err.find(text), std::string::npos) << "expected: " << text << "\n" << r.err;
    EXPECT_TRUE(empty_folder(dir / "out"));
}

TEST(Limits, ResolutionOptionIsNamedWhenItMakesTheFrameTooLarge) {
    expect_refused("--resolution 65535 65535", "error: --resolution 65535 65535: the frame needs ");
}

TEST(Limits, MaxMemoryBoundsTheFrame) {
    TempDir dir;
    write_text(dir / "s.mi", every_buffer_scene("16 12"));
    const RunResult small = render(dir / "s.mi", dir / "small", "--threads 1 --max-memory 16K");
    EXPECT_EQ(small.exit_code, 2) << small.err;
    EXPECT_NE(small.err.find("s.mi:12:39: error: "), std::string::npos) << small.err;
    EXPECT_NE(small.err.find("for 16 x 12 pixels of 12 buffers and 1 thread's sample blocks, "
                             "more than the 16.0 KiB available (--max-memory)"),
              std::string::npos)
        << small.err;
    EXPECT_TRUE(empty_folder(dir / "small"));
    const RunResult enough = render(dir / "s.mi", dir / "enough", "--threads 1 --max-memory 1G");
    EXPECT_EQ(enough.exit_code, 0) << enough.err;
    EXPECT_TRUE(fs::exists(dir / "enough" / "all.exr"));
}

TEST(Limits, MaxMemoryNeedsASize) {
    for (const char* bad : {"2X", "0", "-1", "lots"})
        expect_refused(std::string("--max-memory ") + bad, "--max-memory needs a size");
    expect_refused("--max-memory", "--max-memory needs a size");
}

TEST(Limits, FilterOptionIsBounded) {
    expect_refused("--filter gauss 3e9 3e9", "--filter: widths must not exceed 256 pixels");
}

TEST(Limits, ExhaustedMemoryIsAMessageNotAnAbort) {
    // The estimate passes (--max-memory says so), the address space does not: the planes'
    // calloc fails and the last resort reports it (exit 1, not 134).
#if defined(__SANITIZE_THREAD__)
    GTEST_SKIP() << "ThreadSanitizer maps its shadow memory at start-up: under ulimit -v the "
                    "process cannot start, and TSan has no allocation limit to use instead";
#endif
    TempDir dir;
    write_text(dir / "s.mi", every_buffer_scene("30000 30000"));
#if defined(__SANITIZE_ADDRESS__)
    // AddressSanitizer reserves terabytes of address space for its shadow, so ulimit -v would
    // stop it from starting; its own allocation limit makes the big calloc fail instead.
    const std::string limit =
        "ASAN_OPTIONS=\"$ASAN_OPTIONS:allocator_may_return_null=1:max_allocation_size_mb=2900\" ";
#else
    const std::string limit = "ulimit -v 3000000 && ";
#endif
    const std::string cmd = limit + shell_quote((binary_dir() / "fbtrace").string()) + " " +
                            shell_quote((dir / "s.mi").string()) + " --quiet --threads 1 " +
                            "--max-memory 1T --outdir " + shell_quote((dir / "out").string());
    const RunResult r = run(cmd);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("error: out of memory"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "all.exr"));
}

}  // namespace
}  // namespace fbtrace::test
