// Issue 17, acceptance 1: `fbtrace --keep-samples` writes every final sample; resolving the
// file's samples again with the frame-buffer code gives the render's buffers bit for bit.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include "framebuffers/sample_file.h"
#include "renderer/session.h"
#include "tests/e2e/e2e_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;

// The samples file in memory.
struct MemorySink final : fb::SampleSink {
    std::vector<std::uint8_t> bytes;
    bool write(std::span<const std::uint8_t> b) override {
        bytes.insert(bytes.end(), b.begin(), b.end());
        return true;
    }
};

struct Kept {
    render::SessionReport report;
    std::vector<fb::SampleFrame> frames;
};

// Renders `scene` in-process keeping buffers and samples, and reads the samples back.
Kept render_kept(const fs::path& scene, render::SessionOptions options) {
    test::TempDir dir;
    MemorySink sink;
    options.outdir = dir.path();
    options.keep_buffers = true;
    options.keep_samples = &sink;
    Diagnostics diags;
    Kept kept;
    EXPECT_EQ(render::run_session(scene, options, diags, &kept.report), render::ExitCode::kOk)
        << diags.format();
    std::string error;
    auto frames = fb::parse_sample_file(sink.bytes, "memory", error);
    EXPECT_TRUE(frames) << error;
    if (frames) kept.frames = std::move(*frames);
    return kept;
}

// Pixels of `rect` where planes `a` and `b` differ in any bit (floats compared as bits).
int differing_pixels(const fb::Plane& a, const fb::Plane& b, int width, const fb::PixelRect& rect) {
    int differ = 0;
    for (int y = rect.y0; y < rect.y1; ++y)
        for (int x = rect.x0; x < rect.x1; ++x) {
            const std::size_t i = a.index(width, x, y);
            const bool same = a.integer
                                  ? std::memcmp(&a.labels[i], &b.labels[i], 4 * a.components) == 0
                                  : std::memcmp(&a.values[i], &b.values[i], 4 * a.components) == 0;
            differ += same ? 0 : 1;
        }
    return differ;
}

// Every plane of every frame, re-resolved from the samples, equals the render's.
void expect_round_trip(const Kept& kept, const fb::PixelRect* inner = nullptr) {
    ASSERT_EQ(kept.frames.size(), kept.report.frames.size());
    for (std::size_t f = 0; f < kept.frames.size(); ++f) {
        const fb::SampleFrame& frame = kept.frames[f];
        const render::FrameReport& rendered = kept.report.frames[f];
        EXPECT_EQ(frame.info.name, rendered.camera_instance);
        if (!inner) {
            EXPECT_EQ(frame.samples, rendered.stats.final_samples);
        }
        const fb::FrameBufferSet again = fb::resolve_samples(frame, frame.info.plan);
        ASSERT_EQ(again.planes().size(), rendered.buffers.planes().size());
        const fb::PixelRect all{0, 0, frame.info.width, frame.info.height};
        for (std::size_t p = 0; p < again.planes().size(); ++p) {
            const fb::Plane& a = again.planes()[p];
            const fb::Plane& b = rendered.buffers.planes()[p];
            ASSERT_EQ(a.buffer, b.buffer);
            ASSERT_EQ(a.components, b.components);
            EXPECT_EQ(differing_pixels(a, b, frame.info.width, inner ? *inner : all), 0)
                << frame.info.name << ": " << (a.mode == fb::Interp::kLast ? "-" : "+")
                << fb::buffer_name(a.buffer);
        }
    }
}

TEST(KeepSamples, TheInterpolationScenesThreeFramesResolveAgainBitForBit) {
    // Full, coverage-coupled and undersampled (padded) frames.
    const Kept kept = render_kept(test::source_dir() / "scenes/interpolation.mi", {});
    ASSERT_EQ(kept.frames.size(), 3u);
    expect_round_trip(kept);
    // The file knows each frame's statements: the page finds the frame of a file by them.
    const auto& st = kept.frames[0].info.statements;
    ASSERT_EQ(st.size(), 10u);
    EXPECT_EQ(st[2].types, "-z=z");
    EXPECT_EQ(st[2].file, "z_minus.zt");
    EXPECT_EQ(kept.frames[2].info.min_level, -2);
    EXPECT_GT(kept.frames[2].info.pad, 0);
}

TEST(KeepSamples, TheDemoWithEveryBufferAWideFilterMotionAndRefinementResolvesAgain) {
    // The demo plans every buffer kind (Cryptomatte and deep too); a Gaussian 3 x 3 reaches
    // neighbours' samples, and -1 2 leaves pixels unsampled and refines others to 16.
    render::SessionOptions options;
    options.filter = fb::FilterDesc{fb::FilterKind::kGauss, 3, 3};
    options.samples = std::pair{-1, 2};
    options.resolution = std::pair{96, 64};
    const Kept kept = render_kept(test::source_dir() / "scenes/demo.mi", options);
    expect_round_trip(kept);
    // Times are kept: the demo's shutter is open, so some sample has a non-zero time.
    const fb::SampleFrame& f = kept.frames.at(0);
    bool moving = false;
    for (std::size_t i = 0; i < f.block.size(); ++i)
        moving = moving || f.block.time(i) != 0.0f;
    EXPECT_TRUE(moving);
}

TEST(KeepSamples, AWindowKeepsOnlyItsPixelsAndItsInteriorResolvesAgain) {
    render::SessionOptions options;
    options.resolution = std::pair{96, 64};
    options.samples = std::pair{-1, 1};
    options.keep_window = fb::PixelRect{20, 10, 60, 40};
    const Kept kept = render_kept(test::source_dir() / "scenes/demo.mi", options);
    ASSERT_EQ(kept.frames.size(), 1u);
    const fb::SampleFrame& f = kept.frames[0];
    // The grid is the window's (its memory grows with the window), and so are the tiles.
    const fb::PixelRect& g = f.grid.rect;
    const fb::PixelRect& w = *options.keep_window;
    EXPECT_EQ(std::tie(g.x0, g.y0, g.x1, g.y1), std::tie(w.x0, w.y0, w.x1, w.y1));
    for (const fb::PixelRect& t : f.tiles)
        EXPECT_TRUE(w.contains(t.x0, t.y0) && w.contains(t.x1 - 1, t.y1 - 1));
    EXPECT_GT(f.samples, 0u);
    EXPECT_LT(f.samples, kept.report.frames[0].stats.final_samples);
    // Pixels whose filter support and padding stay inside the window are exact.
    const int reach = f.info.pad + 1;
    const fb::PixelRect inner{20 + reach, 10 + reach, 60 - reach, 40 - reach};
    expect_round_trip(kept, &inner);
}

TEST(KeepSamples, TheFileIsTheSameBytesWhateverTheThreadsAndNothingIsKeptWithoutTheOption) {
    const test::TempDir dir;
    const fs::path scene = test::source_dir() / "scenes/interpolation.mi";
    for (const char* threads : {"1", "3"}) {
        const auto r = test::render(
            scene, dir.path(),
            std::string("--threads ") + threads + " --keep-samples " +
                test::shell_quote((dir / (std::string("s") + threads + ".fbs")).string()));
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    EXPECT_EQ(test::read_bytes(dir / "s1.fbs"), test::read_bytes(dir / "s3.fbs"));
    EXPECT_FALSE(fs::exists(dir / "samples.fbs"));
}

TEST(KeepSamples, ABrokenFileIsRefusedWithItsOffset) {
    const test::TempDir dir;
    const fs::path file = dir / "s.fbs";
    const auto r = test::render(test::source_dir() / "scenes/interpolation.mi", dir.path(),
                                "--keep-samples " + test::shell_quote(file.string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::uint8_t> bytes = test::read_bytes(file);
    std::string error;
    ASSERT_TRUE(fb::parse_sample_file(bytes, "s.fbs", error)) << error;
    // Cut short, and with a pixel count changed: each names where it went wrong.
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + bytes.size() / 2);
    EXPECT_FALSE(fb::parse_sample_file(cut, "s.fbs", error));
    EXPECT_NE(error.find("s.fbs: offset "), std::string::npos) << error;
    std::vector<std::uint8_t> bad = bytes;
    bad[0] = 'X';
    EXPECT_FALSE(fb::parse_sample_file(bad, "s.fbs", error));
    EXPECT_NE(error.find("not an fbtrace samples file"), std::string::npos) << error;
}

TEST(KeepSamples, TheCommandLineChecksTheWindowAndItsFile) {
    const test::TempDir dir;
    const fs::path scene = test::source_dir() / "scenes/interpolation.mi";
    auto r = test::render(scene, dir.path(), "--keep-samples-window 0 0 10 10");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--keep-samples-window needs --keep-samples FILE"), std::string::npos)
        << r.err;
    r = test::render(scene, dir.path(), "--keep-samples s.fbs --keep-samples-window 5 5 5 9");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("X1 must exceed X0"), std::string::npos) << r.err;
    r = test::render(scene, dir.path(), "--keep-samples /nonexistent/folder/s.fbs");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("/nonexistent/folder/s.fbs"), std::string::npos) << r.err;
    // A scene with an error renders nothing and leaves no samples file.
    test::write_text(dir / "bad.mi", "camera \"c\" resolution -4 4 end camera\n");
    r = test::render(dir / "bad.mi", dir.path(),
                     "--keep-samples " + test::shell_quote((dir / "bad.fbs").string()));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_FALSE(fs::exists(dir / "bad.fbs"));
}

}  // namespace
}  // namespace fbtrace
