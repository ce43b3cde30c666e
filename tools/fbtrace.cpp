// fbtrace: renders a mental ray .mi scene and runs its output statements (DESIGN.md).
#include <fcntl.h>
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "framebuffers/data_type.h"
#include "output/byte_sink.h"
#include "output/formats/format.h"
#include "renderer/session.h"
#ifdef FBTRACE_MPI
#include "tools/mpi_exchange.h"
#endif

namespace {

using fbtrace::Diagnostics;
using fbtrace::render::ExitCode;
using fbtrace::render::Limits;
using fbtrace::render::SessionOptions;

constexpr const char* kUsage =
    "usage: fbtrace SCENE.mi [--outdir DIR] [--threads N] [--samples MIN MAX]\n"
    "                        [--contrast R G B A] [--filter NAME W H] [--resolution W H]\n"
    "                        [--include DIR] [--safe] [--max-memory SIZE] [--strict]\n"
    "                        [--quiet] [--progress] [--stats] [--keep-samples FILE]\n"
    "                        [--keep-samples-window X0 Y0 X1 Y1]\n"
    "       fbtrace --list-formats | --list-types | --list-shaders [SCENE.mi] | --version |\n"
    "               --help\n";

constexpr const char* kHelp =
    "Renders every `render` statement of a mental ray .mi scene and runs the camera's output\n"
    "statements in order: every frame buffer (rgba, z, n, m, tag, coverage, fb0-fb7) that an\n"
    "output names is computed, resolved with mental ray's +/- rules and written.\n"
    "\n"
    "  --outdir DIR         relative output file names resolve against DIR (default: .)\n"
    "  --threads N          worker threads (default: every core); results do not depend on N\n"
    "  --samples MIN MAX    override the options' sample levels (4^level samples per pixel)\n"
    "  --contrast R G B A   override the refinement contrast\n"
    "  --filter NAME W H    override the pixel filter (box, triangle, gauss, mitchell, lanczos)\n"
    "  --resolution W H     override the camera's resolution\n"
    "  --include DIR        add DIR to the $include search path (repeatable)\n"
    "  --safe               for scenes from elsewhere: refuse every native shader library\n"
    "                       (`link`), keep output files in the output folder and $include\n"
    "                       and OBJ files in the scene's and the --include folders, lower\n"
    "                       the limits (docs/security.md)\n"
    "  --max-memory SIZE    the memory a frame may take (bytes, or with K, M, G, T: 512M,\n"
    "                       2G; default: physical memory, 2G with --safe); checked before\n"
    "                       allocating, a larger frame is an error (exit 2)\n"
    "  --strict             missing libraries and unknown shaders are errors (exit 2), not\n"
    "                       warnings that skip the statement\n"
    "  --quiet              print nothing but errors, warnings and the last line\n"
    "  --progress           show a progress bar on stderr even when it is not a terminal\n"
    "  --stats              print the time of each stage (parse, prepare, BVH build, render,\n"
    "                       resolve, output) and the output stage's share of the run\n"
    "  --keep-samples FILE  also write every final sample of every frame to FILE (relative\n"
    "                       to the current folder), with the plan that resolved them: the\n"
    "                       samples file of docs/samples-file.md, which fbview shows\n"
    "  --keep-samples-window X0 Y0 X1 Y1  keep only the samples of the pixels X0 <= x < X1,\n"
    "                       Y0 <= y < Y1 (y = 0 is the bottom row)\n"
    "  --list-formats       print the file formats and the data types each accepts\n"
    "  --list-types         print the data types and the user buffer contents\n"
    "  --list-shaders [SCENE.mi]  print the output shaders (with a scene: and those of the\n"
    "                       libraries it links), their buffers and parameters\n"
    "  --version            print the version\n"
    "\n"
    "Exit codes: 0 success (output statements naming unknown or unloadable shaders are skipped\n"
    "with a warning, and the last line counts them), 1 a render or output failed, 2 bad usage\n"
    "or bad input (--strict: also a skipped statement). Nothing is rendered when any error is\n"
    "found; every output folder is created before rendering.\n"
    "\n"
    "Under mpirun (mpirun -np N fbtrace SCENE.mi ...), one frame is rendered across the N ranks,\n"
    "each with its own --threads, and rank 0 writes the files: the same bytes as one process\n"
    "(docs/distributed.md).\n"
    "\n"
    "Companion tools (each with --help): fbinfo [-p] FILE... (what a file holds, statistics),\n"
    "fbsheet FILE|DIR... -o SHEET.png (a contact sheet of the buffers), fbview DIR -o PAGE.html\n"
    "(a page with a pixel probe and, with --keep-samples, every rule's samples), fbconvert IN\n"
    "OUT [FORMAT [TYPE]], fbdiff A B [--threshold T].\n";

int usage_error(const std::string& message) {
    std::cerr << "fbtrace: error: " << message << "\n" << kUsage;
    return static_cast<int>(ExitCode::kBadInput);
}

bool parse_int(std::string_view s, int& out) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parse_float(const std::string& s, float& out) {
    char* end = nullptr;
    out = std::strtof(s.c_str(), &end);
    return !s.empty() && end == s.c_str() + s.size();
}

std::string list_types() {
    std::string out = "type        comp  bits  buffer\n";
    for (const auto& d : fbtrace::fb::data_types()) {
        char line[160];
        if (d.components == 0)  // Cryptomatte: the statement's ranks decide the count
            std::snprintf(line, sizeof line,
                          "%-15s 2 x ranks  %d  exr only, fbtrace's Cryptomatte (`ranks N`, "
                          "default %d)",
                          std::string(d.name).c_str(), d.bits, fbtrace::fb::kDefaultRanks);
        else
            std::snprintf(line, sizeof line, "%-10s  %4d  %4d  %s", std::string(d.name).c_str(),
                          d.components, d.bits,
                          std::string(fbtrace::fb::buffer_name(d.buffer)).c_str());
        out += line;
        // The seed's synonyms (s for a) say which type's files they write.
        const fbtrace::fb::DataTypeId same = fbtrace::fb::canonical_type(d.id);
        if (same != d.id)
            out += "    the same as " + std::string(fbtrace::fb::data_type(same).name);
        out += '\n';
    }
    // What a user buffer holds is its content, beside its type.
    out += "\nuser buffer contents (\"fbN content\"):\n";
    for (int c = 0; c < fbtrace::fb::kUserContentCount; ++c) {
        const auto content = static_cast<fbtrace::fb::UserContent>(c);
        char line[64];
        std::snprintf(line, sizeof line, "%-15s ",
                      std::string(fbtrace::fb::name_of(content)).c_str());
        out += line;
        out += fbtrace::fb::content_meaning(content);
        out += '\n';
    }
    return out;
}

// A progress bar with percentage and ETA on stderr.
class Progress {
  public:
    explicit Progress(bool on) : on_(on), start_(std::chrono::steady_clock::now()) {}
    void update(int frame, int done, int total) {
        if (!on_) return;
        std::lock_guard<std::mutex> lock(mutex_);
        if (frame != frame_) {
            frame_ = frame;
            start_ = std::chrono::steady_clock::now();
        }
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        const double fraction = total > 0 ? static_cast<double>(done) / total : 1.0;
        const double eta = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
        const int width = 40;
        const int filled = static_cast<int>(fraction * width);
        std::fprintf(stderr, "\rframe %d [%s%s] %3d%%  ETA %5.1fs", frame + 1,
                     std::string(static_cast<std::size_t>(filled), '#').c_str(),
                     std::string(static_cast<std::size_t>(width - filled), '.').c_str(),
                     static_cast<int>(fraction * 100), eta);
        if (done == total) std::fputc('\n', stderr);
        std::fflush(stderr);
    }

  private:
    bool on_;
    std::mutex mutex_;
    int frame_ = -1;
    std::chrono::steady_clock::time_point start_;
};

// The last line of a run: files written, statements skipped, and the exit code.
std::string summary_line(const fbtrace::render::SessionReport& report, ExitCode code,
                         const Diagnostics& diags) {
    if (code == ExitCode::kBadInput) {
        const int n = diags.error_count();
        return "fbtrace: " + std::to_string(n) + (n == 1 ? " error" : " errors") +
               ", nothing rendered (exit 2)";
    }
    std::size_t written = 0, skipped = 0;
    for (const auto& f : report.frames) {
        written += f.written.size();
        skipped += f.skipped_statements;
    }
    std::string line = "fbtrace: " + std::to_string(written) + (written == 1 ? " file" : " files") +
                       " written, " + std::to_string(skipped) +
                       (skipped == 1 ? " output statement" : " output statements") + " skipped";
    if (skipped > 0) line += " (unknown or unloadable shaders; --strict makes this exit 2)";
    if (code == ExitCode::kFailed) line += ", some output failed";
    return line + " (exit " + std::to_string(static_cast<int>(code)) + ")";
}

// What the command line asks for.
struct CommandLine {
    SessionOptions options;
    std::string scene;
    bool quiet = false;
    bool force_progress = false;
    bool stats = false;
    std::optional<std::uint64_t> max_memory;
    std::string keep_samples;  // --keep-samples FILE
};

// The options that print something and end the run where they stand (the options before
// them apply: --list-shaders reads a scene with them).
using Action = int (*)(const std::vector<std::string>& args, std::size_t at,
                       const SessionOptions& options);

int print_help(const std::vector<std::string>&, std::size_t, const SessionOptions&) {
    std::cout << kUsage << "\n" << kHelp;
    return 0;
}

int print_version(const std::vector<std::string>&, std::size_t, const SessionOptions&) {
    std::cout << "fbtrace " << FBTRACE_VERSION << "\n";
    return 0;
}

int print_formats(const std::vector<std::string>&, std::size_t, const SessionOptions&) {
    std::cout << fbtrace::output::format_table();
    return 0;
}

int print_types(const std::vector<std::string>&, std::size_t, const SessionOptions&) {
    std::cout << list_types();
    return 0;
}

// Built-ins, and with a scene after it the libraries that scene links.
int print_shaders(const std::vector<std::string>& args, std::size_t at,
                  const SessionOptions& options) {
    Diagnostics diags;
    const std::filesystem::path scene_path =
        at + 1 < args.size() && args[at + 1].rfind('-', 0) != 0 ? args[at + 1] : "";
    const std::string table =
        fbtrace::render::shader_table(scene_path.empty() ? nullptr : &scene_path, options, diags);
    std::cerr << diags.format();
    std::cout << table;
    return diags.has_errors() ? 2 : 0;
}

constexpr std::array<std::pair<std::string_view, Action>, 6> kActions = {{
    {"--help", print_help},
    {"-h", print_help},
    {"--version", print_version},
    {"--list-formats", print_formats},
    {"--list-types", print_types},
    {"--list-shaders", print_shaders},
}};

// An option's values (the arguments after it) into the command line: an error message, or
// empty.
using OptionReader = std::string (*)(std::span<const std::string> values, CommandLine& line);

struct CommandOption {
    std::string_view name;
    std::size_t value_count;
    const char* missing;  // the error when fewer values follow
    OptionReader read;
};

std::string read_outdir(std::span<const std::string> values, CommandLine& line) {
    line.options.outdir = values[0];
    return "";
}

std::string read_threads(std::span<const std::string> values, CommandLine& line) {
    int n = 0;
    if (!parse_int(values[0], n) || n < 1) return "--threads needs a positive integer";
    line.options.threads = n;
    return "";
}

std::string read_samples(std::span<const std::string> values, CommandLine& line) {
    int lo = 0, hi = 0;
    if (!parse_int(values[0], lo) || !parse_int(values[1], hi))
        return "--samples needs two integers MIN MAX";
    if (lo > hi) return "--samples: MIN must not exceed MAX";
    if (hi > 8 || lo < -8) return "--samples: levels must lie in -8..8";
    line.options.samples = {lo, hi};
    return "";
}

std::string read_contrast(std::span<const std::string> values, CommandLine& line) {
    std::array<float, 4> c{};
    for (int k = 0; k < 4; ++k)
        if (!parse_float(values[k], c[k]) || c[k] < 0)
            return "--contrast needs four non-negative numbers";
    line.options.contrast = c;
    return "";
}

std::string read_filter(std::span<const std::string> values, CommandLine& line) {
    const auto kind = fbtrace::fb::find_filter(values[0]);
    float w = 0, h = 0;
    if (!kind) return "unknown filter \"" + values[0] + "\"";
    if (!parse_float(values[1], w) || !parse_float(values[2], h) || w <= 0 || h <= 0)
        return "--filter needs positive widths";
    if (!(w <= fbtrace::render::kMaxFilterWidth && h <= fbtrace::render::kMaxFilterWidth))
        return "--filter: widths must not exceed 256 pixels";
    line.options.filter = fbtrace::fb::FilterDesc{*kind, w, h};
    return "";
}

std::string read_resolution(std::span<const std::string> values, CommandLine& line) {
    int w = 0, h = 0;
    if (!parse_int(values[0], w) || !parse_int(values[1], h) || w < 1 || h < 1)
        return "--resolution needs two positive integers W H";
    line.options.resolution = {w, h};
    return "";
}

std::string read_include(std::span<const std::string> values, CommandLine& line) {
    line.options.include_path.emplace_back(values[0]);
    return "";
}

std::string read_max_memory(std::span<const std::string> values, CommandLine& line) {
    line.max_memory = fbtrace::render::parse_size(values[0]);
    if (!line.max_memory)
        return "--max-memory needs a size in bytes, or with K, M, G or T (512M, 2G), not \"" +
               values[0] + "\"";
    return "";
}

std::string set_safe(std::span<const std::string>, CommandLine& line) {
    line.options.safe = true;
    return "";
}

std::string set_strict(std::span<const std::string>, CommandLine& line) {
    line.options.strict = true;
    return "";
}

std::string set_quiet(std::span<const std::string>, CommandLine& line) {
    line.quiet = true;
    return "";
}

std::string set_progress(std::span<const std::string>, CommandLine& line) {
    line.force_progress = true;
    return "";
}

std::string set_stats(std::span<const std::string>, CommandLine& line) {
    line.stats = true;
    return "";
}

std::string read_keep_samples(std::span<const std::string> values, CommandLine& line) {
    if (values[0].empty()) return "--keep-samples needs a file name";
    line.keep_samples = values[0];
    return "";
}

std::string read_keep_window(std::span<const std::string> values, CommandLine& line) {
    int v[4] = {};
    for (int k = 0; k < 4; ++k)
        if (!parse_int(values[k], v[k]) || v[k] < 0)
            return "--keep-samples-window needs four non-negative integers X0 Y0 X1 Y1";
    if (v[2] <= v[0] || v[3] <= v[1])
        return "--keep-samples-window: X1 must exceed X0 and Y1 must exceed Y0";
    line.options.keep_window = fbtrace::fb::PixelRect{v[0], v[1], v[2], v[3]};
    return "";
}

constexpr std::array<CommandOption, 15> kOptions = {{
    {"--outdir", 1, "--outdir needs a folder", read_outdir},
    {"--threads", 1, "--threads needs a positive integer", read_threads},
    {"--samples", 2, "--samples needs two integers MIN MAX", read_samples},
    {"--contrast", 4, "--contrast needs four numbers R G B A", read_contrast},
    {"--filter", 3, "--filter needs NAME W H", read_filter},
    {"--resolution", 2, "--resolution needs two positive integers W H", read_resolution},
    {"--include", 1, "--include needs a folder", read_include},
    {"--safe", 0, "", set_safe},
    {"--max-memory", 1, "--max-memory needs a size (512M, 2G)", read_max_memory},
    {"--strict", 0, "", set_strict},
    {"--quiet", 0, "", set_quiet},
    {"--progress", 0, "", set_progress},
    {"--stats", 0, "", set_stats},
    {"--keep-samples", 1, "--keep-samples needs a file name", read_keep_samples},
    {"--keep-samples-window", 4, "--keep-samples-window needs X0 Y0 X1 Y1", read_keep_window},
}};

// Reads the arguments in order into `line`: an exit code when the run ends there (an action
// ran, or a usage error was reported), nullopt to render.
std::optional<int> read_command_line(const std::vector<std::string>& args, CommandLine& line) {
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        const auto action = std::find_if(kActions.begin(), kActions.end(),
                                         [&](const auto& row) { return row.first == a; });
        if (action != kActions.end()) {
            line.options.limits = Limits::for_run(line.options.safe, line.max_memory);
            return action->second(args, i, line.options);
        }
        const auto option = std::find_if(kOptions.begin(), kOptions.end(),
                                         [&](const CommandOption& row) { return row.name == a; });
        if (option != kOptions.end()) {
            if (i + option->value_count >= args.size()) return usage_error(option->missing);
            const std::string error =
                option->read(std::span(args).subspan(i + 1, option->value_count), line);
            if (!error.empty()) return usage_error(error);
            i += option->value_count;
        } else if (!a.empty() && a[0] == '-') {
            return usage_error("unknown option \"" + a + "\"");
        } else if (line.scene.empty()) {
            line.scene = a;
        } else {
            return usage_error("more than one scene file given");
        }
    }
    if (line.scene.empty()) return usage_error("no scene file given");
    if (line.options.keep_window && line.keep_samples.empty())
        return usage_error("--keep-samples-window needs --keep-samples FILE");
    line.options.limits = Limits::for_run(line.options.safe, line.max_memory);
    return std::nullopt;
}

// Per frame: its size, samples and times, and the files it wrote.
void print_frames(const fbtrace::render::SessionReport& report) {
    for (const auto& f : report.frames) {
        const double px = static_cast<double>(f.width) * f.height;
        std::fprintf(stderr,
                     "fbtrace: %s: %dx%d, %.2f samples/pixel, %.3f s render, %.3f s build\n",
                     f.camera_instance.c_str(), f.width, f.height,
                     px > 0 ? static_cast<double>(f.stats.final_samples) / px : 0.0,
                     f.stats.seconds, f.build_seconds);
        for (const auto& p : f.written)
            std::fprintf(stderr, "  wrote %s\n", p.c_str());
    }
}

// --stats: the run's time by stage, every frame's stages summed. The resolve runs inside the
// tiles, so its wall time is the render's wall time split by the tiles' thread-seconds.
void print_stats(const fbtrace::render::SessionReport& report) {
    double build = 0, render = 0, resolve = 0, output = 0;
    for (const auto& f : report.frames) {
        build += f.build_seconds;
        render += f.stats.seconds;
        if (f.stats.tile_seconds > 0)
            resolve += f.stats.seconds * f.stats.resolve_seconds / f.stats.tile_seconds;
        output += f.output_seconds;
    }
    const double total = report.total_seconds;
    std::fprintf(stderr,
                 "fbtrace: stats: parse %.3f s, prepare %.3f s, build %.3f s, render %.3f s "
                 "(resolve %.3f s of it), output %.3f s; total %.3f s, output %.1f%% of it\n",
                 report.parse_seconds, report.prepare_seconds, build, render, resolve, output,
                 total, total > 0 ? 100.0 * output / total : 0.0);
}

// The run, with what the command line asks for. In a distributed run only rank 0 prints: it
// reports the other ranks' failures (renderer/tile_exchange.h).
// --keep-samples: the samples file, written to a temporary name beside it and renamed once
// the run ends (bad input, or a file that could not be written, leaves none behind).
struct SampleFile final : fbtrace::fb::SampleSink {
    fbtrace::output::ByteSink sink;
    bool write(std::span<const std::uint8_t> bytes) override {
        sink.put_bytes(bytes);
        return sink.ok();
    }
    ExitCode finish(ExitCode code, const std::string& path, Diagnostics& diags) {
        if (code == ExitCode::kBadInput || !sink.ok()) {
            if (!sink.ok()) diags.error({path}, sink.error());
            sink.abandon();
            return code == ExitCode::kOk ? ExitCode::kFailed : code;
        }
        if (!sink.commit()) {
            diags.error({path}, sink.error());
            return ExitCode::kFailed;
        }
        return code;
    }
};

int run(CommandLine& line) {
    SessionOptions& options = line.options;
    // Asked only once the scene is parsed: a distributed run's rank is known when MPI has
    // started, and MPI starts during the parse.
    const auto speaks = [&] { return !options.exchange || options.exchange->rank() == 0; };
    Progress progress(!line.quiet && (line.force_progress || isatty(STDERR_FILENO)));
    options.progress = [&](int frame, int done, int total) {
        if (speaks()) progress.update(frame, done, total);
    };

    Diagnostics diags;
    fbtrace::render::SessionReport report;
    SampleFile samples;
    if (!line.keep_samples.empty()) {
        if (options.exchange)
            return usage_error(
                "--keep-samples cannot be used in a distributed run (mpirun): "
                "render the scene in one process");
        if (!samples.sink.open_file(line.keep_samples)) {
            std::cerr << "fbtrace: error: " << samples.sink.error() << "\n";
            return static_cast<int>(ExitCode::kFailed);
        }
        options.keep_samples = &samples;
    }
    ExitCode code = fbtrace::render::run_session(line.scene, options, diags, &report);
    if (options.keep_samples) code = samples.finish(code, line.keep_samples, diags);
    if (options.exchange && options.exchange->failed_alone()) {
        // The other ranks cannot learn this failure: this rank says it, and the run ends.
        // One write: mpirun prints its own notice of the abort as it comes, and would split a
        // message written piece by piece (std::cerr writes each piece at once).
        const std::string said =
            "fbtrace: rank " + std::to_string(options.exchange->rank()) + ": " + diags.format();
        std::fwrite(said.data(), 1, said.size(), stderr);
        std::fflush(stderr);
        options.exchange->abort(static_cast<int>(code));
    }
    if (!speaks()) return static_cast<int>(code);
    std::cerr << diags.format();
    if (!line.quiet) print_frames(report);
    if (line.stats) print_stats(report);
    std::fprintf(stderr, "%s\n", summary_line(report, code, diags).c_str());
    return static_cast<int>(code);
}

#ifdef FBTRACE_MPI
// Every rank reads the same command line before MPI has said which rank it is: only the
// launcher's rank 0 (OMPI_COMM_WORLD_RANK, PMIX_RANK or PMI_RANK; printed too where none is
// set) prints what reading it prints: usage errors, --help, --version and the lists.
class FirstRankSpeaks {
  public:
    FirstRankSpeaks() {
        int rank = -1;
        for (const char* v : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
            if (const char* s = std::getenv(v); s && rank < 0) rank = std::atoi(s);
        if (rank <= 0) return;
        const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
        if (null < 0) return;
        std::fflush(nullptr);
        out_ = dup(STDOUT_FILENO);
        err_ = dup(STDERR_FILENO);
        dup2(null, STDOUT_FILENO);
        dup2(null, STDERR_FILENO);
        close(null);
    }
    ~FirstRankSpeaks() { speak(); }
    FirstRankSpeaks(const FirstRankSpeaks&) = delete;
    FirstRankSpeaks& operator=(const FirstRankSpeaks&) = delete;
    /// From here on this rank prints again (the render's own messages know the rank).
    void speak() {
        if (out_ < 0) return;
        std::cout.flush();
        std::fflush(nullptr);
        dup2(out_, STDOUT_FILENO);
        dup2(err_, STDERR_FILENO);
        close(out_);
        close(err_);
        out_ = err_ = -1;
    }

  private:
    int out_ = -1, err_ = -1;
};
#endif

#ifndef FBTRACE_MPI
// Started by an MPI launcher (mpirun, mpiexec, srun), fbtrace becomes fbtrace-mpi, its twin
// built beside it with MPI (docs/distributed.md), so that `mpirun -np N fbtrace …` renders one
// frame across the ranks. Otherwise nothing of MPI is loaded. FBTRACE_MPI=0 keeps a plain
// process (each rank rendering the whole scene by itself).
std::optional<int> become_mpi(char** argv) {
    const char* launcher = nullptr;
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
        if (!launcher && std::getenv(v)) launcher = v;
    const char* wanted = std::getenv("FBTRACE_MPI");
    if (!launcher || (wanted && std::string_view(wanted) == "0")) return std::nullopt;
    std::error_code ec;
    const std::filesystem::path twin =
        std::filesystem::read_symlink("/proc/self/exe", ec).parent_path() / "fbtrace-mpi";
    if (!ec) execv(twin.c_str(), argv);
    std::fprintf(stderr,
                 "fbtrace: error: started by an MPI launcher (%s is set), but %s cannot run: %s "
                 "(this build has no MPI: install libopenmpi-dev and build again; FBTRACE_MPI=0 "
                 "renders in every rank alone)\n",
                 launcher, twin.c_str(), ec ? ec.message().c_str() : std::strerror(errno));
    return static_cast<int>(ExitCode::kBadInput);
}
#endif

}  // namespace

int main(int argc, char** argv) {
    // A file-size limit must fail the write (EFBIG), not kill the process.
    std::signal(SIGXFSZ, SIG_IGN);
    // The output stage allocates one converted image per statement and frees it once written.
    // glibc would map each such block fresh and unmap it on free, so every conversion faulted
    // its pages in again: about a third of demo.mi's output stage at 1920x1080 on this VM.
    // Kept on the heap and never trimmed, freed images are reused; peak memory is unchanged.
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, INT_MAX);

#ifdef FBTRACE_MPI
    // MPI starts while the command line is read and the scene parsed.
    const std::unique_ptr<fbtrace::tools::MpiExchange> exchange =
        fbtrace::tools::MpiExchange::start();
    FirstRankSpeaks first_rank_speaks;
#else
    if (const std::optional<int> failed = become_mpi(argv)) return *failed;
#endif
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) return usage_error("no scene file given");
    CommandLine line;
#ifdef FBTRACE_MPI
    line.options.exchange = exchange.get();
#endif
    // run_session turns an exhausted memory into a located error; this is the last resort
    // for what lies outside it (reading the command line, printing the report).
    try {
        if (std::optional<int> done = read_command_line(args, line)) return *done;
#ifdef FBTRACE_MPI
        first_rank_speaks.speak();
#endif
        return run(line);
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr,
                     "fbtrace: error: out of memory; lower the resolution or the "
                     "samples, or pass --max-memory (exit 1)\n");
        return static_cast<int>(ExitCode::kFailed);
    }
}
