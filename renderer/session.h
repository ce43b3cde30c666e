// Session: one run of fbtrace over a scene file — parse, plan, render each `render`
// statement, run its output statements — as a library call the tool and the tests share.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "framebuffers/base/diagnostics.h"
#include "framebuffers/frame_buffer_set.h"
#include "framebuffers/plan.h"
#include "framebuffers/sample_file.h"
#include "renderer/frame_renderer.h"
#include "renderer/limits.h"
#include "renderer/mi/parser.h"
#include "renderer/tile_exchange.h"

namespace fbtrace::render {

/// Command-line overrides and run settings (DESIGN.md "Command line").
struct SessionOptions {
    std::filesystem::path outdir;  // empty: the current folder
    int threads = 0;               // 0: every core
    std::optional<std::pair<int, int>> samples;
    std::optional<std::array<float, 4>> contrast;
    std::optional<fb::FilterDesc> filter;
    std::optional<std::pair<int, int>> resolution;
    /// Load no native library; keep files in their folders (docs/security.md). The tool also
    /// lowers `limits` with it (Limits::for_run).
    bool safe = false;
    bool strict = false;  // warnings about missing libraries and shaders become errors
    std::vector<std::filesystem::path> include_path;
    /// Memory for a frame, sample level, nesting and mesh sizes: the machine's by default.
    Limits limits = Limits::for_run(false, std::nullopt);
    /// Called after each tile: (frame index, tiles done, tiles in the frame).
    std::function<void(int, int, int)> progress;
    /// Keeps each frame's resolved buffers in the report (tests).
    bool keep_buffers = false;
    /// Also measures plain Embree primary-ray throughput on each frame's scene (benchmarks).
    bool measure_raw_embree = false;
    /// `--keep-samples`: every frame's final samples of `keep_window` (default: the whole
    /// frame) go to this sink as a samples file (docs/samples-file.md), tile by tile in
    /// order. Not in a distributed run.
    fb::SampleSink* keep_samples = nullptr;
    std::optional<fb::PixelRect> keep_window;
    /// A distributed run (fbtrace-mpi): this rank's side of the tile exchange. Every rank
    /// renders the tiles it is given; rank 0 alone makes folders, runs the output statements
    /// and reports the other ranks' failures. Null: one process renders everything.
    TileExchange* exchange = nullptr;
};

/// What one frame did.
struct FrameReport {
    std::string camera_instance;
    int width = 0;
    int height = 0;
    FrameStats stats;
    double build_seconds = 0;                // World + Embree scene
    double output_seconds = 0;               // the output statements: convert, shade, write
    double raw_primary_rays_per_second = 0;  // with measure_raw_embree
    std::vector<std::filesystem::path> written;
    std::size_t skipped_statements = 0;  // shader statements skipped (unknown shaders)
    fb::FrameBufferSet buffers;          // only with keep_buffers
    fb::Plan plan;
};

/// What the whole run did.
struct SessionReport {
    double parse_seconds = 0;
    double prepare_seconds = 0;  // validation, world and plan of every frame, output folders
    double total_seconds = 0;    // the whole run_session call
    std::vector<FrameReport> frames;
};

/// Exit codes of DESIGN.md: 0 success, 1 a render or output failed, 2 bad input.
enum class ExitCode { kOk = 0, kFailed = 1, kBadInput = 2 };

/// Renders every `render` statement of `scene`. All messages go to `diags`.
ExitCode run_session(const std::filesystem::path& scene, const SessionOptions& options,
                     Diagnostics& diags, SessionReport* report = nullptr);

/// Parses scene text and validates and plans every frame as a render would (statements,
/// shader parameters, buffers), without rendering or touching the file system beyond what
/// `parse` reads: the fuzz targets' whole path through a scene (tests/fuzz). True if the
/// scene would render.
bool check_scene_text(std::string_view text, const std::string& name,
                      const std::filesystem::path& base_dir, const mi::ParseOptions& parse,
                      const SessionOptions& options, Diagnostics& diags);

/// The output shaders a run can call: the built-ins, plus the libraries `scene` links (if
/// given), as `fbtrace --list-shaders` prints them.
std::string shader_table(const std::filesystem::path* scene, const SessionOptions& options,
                         Diagnostics& diags);

/// The final sample count of every pixel of frame `frame` (bottom row first), sampled as a
/// render would but without output (tests of the sampler's levels and refinement).
std::vector<std::uint32_t> sample_counts_for_scene(const std::filesystem::path& scene,
                                                   const SessionOptions& options,
                                                   Diagnostics& diags, std::size_t frame = 0);

}  // namespace fbtrace::render
