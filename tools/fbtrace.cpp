// fbtrace: renders a mental ray .mi scene and runs its output statements (DESIGN.md).
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "framebuffers/data_type.h"
#include "output/formats/format.h"
#include "renderer/session.h"

namespace {

using fbtrace::Diagnostics;
using fbtrace::render::ExitCode;
using fbtrace::render::SessionOptions;

constexpr const char* kUsage =
    "usage: fbtrace SCENE.mi [--outdir DIR] [--threads N] [--samples MIN MAX]\n"
    "                        [--contrast R G B A] [--filter NAME W H] [--resolution W H]\n"
    "                        [--include DIR] [--safe] [--strict] [--quiet] [--progress]\n"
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
    "  --safe               refuse every native shader library (`link`)\n"
    "  --strict             missing libraries and unknown shaders are errors (exit 2), not\n"
    "                       warnings that skip the statement\n"
    "  --quiet              print nothing but errors, warnings and the last line\n"
    "  --progress           show a progress bar on stderr even when it is not a terminal\n"
    "  --list-formats       print the file formats and the data types each accepts\n"
    "  --list-types         print the data types\n"
    "  --list-shaders [SCENE.mi]  print the output shaders (with a scene: and those of the\n"
    "                       libraries it links), their buffers and parameters\n"
    "  --version            print the version\n"
    "\n"
    "Exit codes: 0 success (output statements naming unknown or unloadable shaders are skipped\n"
    "with a warning, and the last line counts them), 1 a render or output failed, 2 bad usage\n"
    "or bad input (--strict: also a skipped statement). Nothing is rendered when any error is\n"
    "found; every output folder is created before rendering.\n"
    "\n"
    "Companion tools (each with --help): fbinfo [-p] FILE... (what a file holds, statistics),\n"
    "fbsheet FILE|DIR... -o SHEET.png (a contact sheet of the buffers), fbconvert IN OUT\n"
    "[FORMAT [TYPE]], fbdiff A B [--threshold T].\n";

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
        char line[128];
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

}  // namespace

int main(int argc, char** argv) {
    // A file-size limit must fail the write (EFBIG), not kill the process.
    std::signal(SIGXFSZ, SIG_IGN);

    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) return usage_error("no scene file given");

    SessionOptions options;
    std::string scene;
    bool quiet = false;
    bool force_progress = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto need = [&](std::size_t n) {
            if (i + n >= args.size()) return false;
            return true;
        };
        if (a == "--help" || a == "-h") {
            std::cout << kUsage << "\n" << kHelp;
            return 0;
        } else if (a == "--version") {
            std::cout << "fbtrace " << FBTRACE_VERSION << "\n";
            return 0;
        } else if (a == "--list-formats") {
            std::cout << fbtrace::output::format_table();
            return 0;
        } else if (a == "--list-types") {
            std::cout << list_types();
            return 0;
        } else if (a == "--list-shaders") {
            // Built-ins, and with a scene after it the libraries that scene links.
            Diagnostics diags;
            const std::filesystem::path scene_path =
                i + 1 < args.size() && args[i + 1].rfind('-', 0) != 0 ? args[i + 1] : "";
            const std::string table = fbtrace::render::shader_table(
                scene_path.empty() ? nullptr : &scene_path, options, diags);
            std::cerr << diags.format();
            std::cout << table;
            return diags.has_errors() ? 2 : 0;
        } else if (a == "--outdir") {
            if (!need(1)) return usage_error("--outdir needs a folder");
            options.outdir = args[++i];
        } else if (a == "--threads") {
            int n = 0;
            if (!need(1) || !parse_int(args[i + 1], n) || n < 1)
                return usage_error("--threads needs a positive integer");
            options.threads = n;
            ++i;
        } else if (a == "--samples") {
            int lo = 0, hi = 0;
            if (!need(2) || !parse_int(args[i + 1], lo) || !parse_int(args[i + 2], hi))
                return usage_error("--samples needs two integers MIN MAX");
            if (lo > hi) return usage_error("--samples: MIN must not exceed MAX");
            if (hi > 8 || lo < -8) return usage_error("--samples: levels must lie in -8..8");
            options.samples = {lo, hi};
            i += 2;
        } else if (a == "--contrast") {
            std::array<float, 4> c{};
            if (!need(4)) return usage_error("--contrast needs four numbers R G B A");
            for (int k = 0; k < 4; ++k)
                if (!parse_float(args[i + 1 + k], c[k]) || c[k] < 0)
                    return usage_error("--contrast needs four non-negative numbers");
            options.contrast = c;
            i += 4;
        } else if (a == "--filter") {
            if (!need(3)) return usage_error("--filter needs NAME W H");
            const auto kind = fbtrace::fb::find_filter(args[i + 1]);
            float w = 0, h = 0;
            if (!kind) return usage_error("unknown filter \"" + args[i + 1] + "\"");
            if (!parse_float(args[i + 2], w) || !parse_float(args[i + 3], h) || w <= 0 || h <= 0)
                return usage_error("--filter needs positive widths");
            options.filter = fbtrace::fb::FilterDesc{*kind, w, h};
            i += 3;
        } else if (a == "--resolution") {
            int w = 0, h = 0;
            if (!need(2) || !parse_int(args[i + 1], w) || !parse_int(args[i + 2], h) || w < 1 ||
                h < 1)
                return usage_error("--resolution needs two positive integers W H");
            options.resolution = {w, h};
            i += 2;
        } else if (a == "--include") {
            if (!need(1)) return usage_error("--include needs a folder");
            options.include_path.emplace_back(args[++i]);
        } else if (a == "--safe") {
            options.safe = true;
        } else if (a == "--strict") {
            options.strict = true;
        } else if (a == "--quiet") {
            quiet = true;
        } else if (a == "--progress") {
            force_progress = true;
        } else if (!a.empty() && a[0] == '-') {
            return usage_error("unknown option \"" + a + "\"");
        } else if (scene.empty()) {
            scene = a;
        } else {
            return usage_error("more than one scene file given");
        }
    }
    if (scene.empty()) return usage_error("no scene file given");

    Progress progress(!quiet && (force_progress || isatty(STDERR_FILENO)));
    options.progress = [&](int frame, int done, int total) { progress.update(frame, done, total); };

    Diagnostics diags;
    fbtrace::render::SessionReport report;
    const ExitCode code = fbtrace::render::run_session(scene, options, diags, &report);
    std::cerr << diags.format();
    if (!quiet) {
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
    std::fprintf(stderr, "%s\n", summary_line(report, code, diags).c_str());
    return static_cast<int>(code);
}
