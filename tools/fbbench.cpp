// fbbench: render benchmarks. Prints figures; asserts nothing.
//   fbbench            samples and rays per second on generated ~100k and ~1M triangle scenes
//                      at 640×480 and 1, 4, 16 samples per pixel — lit with every buffer, and
//                      z/n/tag only — with parse and BVH times, a raw-Embree baseline measured
//                      in the same run, and the frame-buffer (resolve) share of the tile time
//   fbbench --memory   peak RSS of a 1920×1080 render with every buffer at 1 and 64 spp, each
//                      in a fresh process
//   fbbench --resolve  resolve cost per sample for each buffer kind on a synthetic tile
//   fbbench --write    write throughput (MB/s of pixel data) of every format's default type
//                      on a 1920×1080 image, into a file in --dir, beside OpenImageIO's own
//                      writer of the same format and pixels (tools/bench_write.cpp)
//   fbbench --compress exr at each compression and png at several qualities: size and time
//   fbbench --scaling  the 100k scene, lit with every buffer, on 1 thread and on all cores
//                      alternately, best of --repeats: the times and the speed-up
//   fbbench --startup  start-up of fbtrace, fbinfo, fbdiff (ct, and exr through the module) in
//                      fresh processes beside a trivial C program (tools/bench_startup.cpp)
//   fbbench --load     parse, build and peak RSS of the 1M-triangle OBJ and trilist scenes
//                      (tools/bench_load.cpp)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "framebuffers/convert.h"
#include "framebuffers/resolve.h"
#include "output/formats/format.h"
#include "renderer/sampler.h"
#include "renderer/session.h"
#include "tools/bench_mpi.h"
#include "tools/bench_scaling.h"
#include "tools/bench_scene.h"
#include "tools/bench_startup.h"
#include "tools/bench_load.h"
#include "tools/bench_write.h"
#include "tools/mesh_gen.h"

namespace {

namespace fs = std::filesystem;
using fbtrace::Diagnostics;
using fbtrace::render::ExitCode;
using fbtrace::render::SessionOptions;
using fbtrace::render::SessionReport;
using fbtrace::tools::kAllBuffers;
using fbtrace::tools::kZnTag;
using fbtrace::tools::make_scene;

struct Result {
    bool ok = false;
    SessionReport report;
};

// The fastest of `repeats` renders, with the best raw-Embree figure of those runs.
Result run(const fs::path& scene, int level, int threads, int repeats,
           std::pair<int, int> resolution = {0, 0}) {
    Result best;
    for (int r = 0; r < repeats; ++r) {
        SessionOptions options;
        options.samples = {level, level};
        options.threads = threads;
        options.measure_raw_embree = resolution.first == 0;
        if (resolution.first) options.resolution = resolution;
        Diagnostics diags;
        SessionReport report;
        if (fbtrace::render::run_session(scene, options, diags, &report) != ExitCode::kOk ||
            report.frames.empty()) {
            std::fprintf(stderr, "%s", diags.format().c_str());
            return best;
        }
        const double raw =
            std::max(report.frames[0].raw_primary_rays_per_second,
                     best.ok ? best.report.frames[0].raw_primary_rays_per_second : 0.0);
        if (!best.ok || report.frames[0].stats.seconds < best.report.frames[0].stats.seconds) {
            best.ok = true;
            best.report = std::move(report);
        }
        best.report.frames[0].raw_primary_rays_per_second = raw;
    }
    return best;
}

int throughput(const fs::path& dir, int threads, int repeats, bool big) {
    struct Size {
        const char* name;
        std::size_t triangles;
    };
    std::vector<Size> sizes = {{"100k", 100000}};
    if (big) sizes.push_back({"1M", 1000000});
    std::printf("fbbench: 640x480, best of %d runs, %s threads\n", repeats,
                threads ? std::to_string(threads).c_str() : "all");
    std::printf("%-5s %-8s %4s %10s %8s %10s %9s %11s %6s %9s\n", "mesh", "buffers", "spp",
                "Msamples/s", "Mrays/s", "Mprimary/s", "render s", "raw Mrays/s", "ratio",
                "fb share");
    for (const Size& size : sizes) {
        for (const auto& [label, outputs, tag] :
             {std::tuple{"all", kAllBuffers, "all"}, std::tuple{"z,n,tag", kZnTag, "zntag"}}) {
            const fs::path scene = make_scene(dir, size.name, size.triangles, outputs, tag);
            for (int level : {0, 1, 2}) {
                Result r = run(scene, level, threads, repeats);
                if (!r.ok) return 1;
                const auto& f = r.report.frames[0];
                const double s = f.stats.seconds;
                const double primary = static_cast<double>(f.stats.rays.primary) / s;
                std::printf("%-5s %-8s %4d %10.2f %8.2f %10.2f %9.4f %11.2f %6.2f %8.1f%%\n",
                            size.name, label, 1 << (2 * level), f.stats.final_samples / s / 1e6,
                            (f.stats.rays.primary + f.stats.rays.shadow) / s / 1e6, primary / 1e6,
                            s, f.raw_primary_rays_per_second / 1e6,
                            primary / f.raw_primary_rays_per_second,
                            100.0 * f.stats.resolve_seconds / f.stats.tile_seconds);
                if (level == 0 && outputs == kAllBuffers)
                    std::printf("%-5s parse %.3f s, build (world + BVH) %.3f s, %zu triangles\n",
                                size.name, r.report.parse_seconds, f.build_seconds, size.triangles);
            }
        }
    }
    return 0;
}

// In a fresh child process: render at 1920×1080 with every buffer and print peak RSS.
int memory_child(const fs::path& scene, int level) {
    Result r = run(scene, level, 0, 1, {1920, 1080});
    if (!r.ok) return 1;
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    std::printf("%4d %14.1f %10.2f\n", 1 << (2 * level), usage.ru_maxrss / 1024.0,
                r.report.frames[0].stats.seconds);
    return 0;
}

int memory(const fs::path& dir, const char* self) {
    const fs::path scene = make_scene(dir, "100k", 100000, kAllBuffers, "all");
    std::printf("fbbench --memory: 1920x1080, every buffer, 100k triangles\n");
    std::printf("%4s %14s %10s\n", "spp", "peak RSS MiB", "render s");
    std::fflush(stdout);
    for (int level : {0, 3}) {
        const pid_t pid = fork();
        if (pid == 0) {
            const std::string l = std::to_string(level);
            execl(self, self, "--memory-child", scene.c_str(), l.c_str(), nullptr);
            _exit(127);
        }
        int status = 0;
        waitpid(pid, &status, 0);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return 1;
    }
    return 0;
}

constexpr int kResolveTile = 64, kResolveSpp = 16;

// The synthetic tile: kResolveSpp samples per pixel on a 4x4 lattice, with hashed values in
// every channel the plan has (one sample in 8 a miss).
void fill_resolve_tile(fbtrace::fb::SampleBlock& block, fbtrace::fb::PixelGrid& grid) {
    using namespace fbtrace::fb;
    grid.reset({0, 0, kResolveTile, kResolveTile}, false);
    for (int y = 0; y < kResolveTile; ++y)
        for (int x = 0; x < kResolveTile; ++x) {
            const std::size_t first = block.append(kResolveSpp);
            grid.begin[grid.index(x, y)] = static_cast<std::uint32_t>(first);
            grid.count[grid.index(x, y)] = kResolveSpp;
            for (int i = 0; i < kResolveSpp; ++i) {
                const std::size_t k = first + static_cast<std::size_t>(i);
                const std::uint64_t h = fbtrace::render::mix64(k);
                const float u = static_cast<float>(h & 0xffff) / 65536.0f;
                block.x(k) = static_cast<float>(x) + (static_cast<float>(i % 4) + 0.5f) / 4;
                block.y(k) = static_cast<float>(y) + (static_cast<float>(i / 4) + 0.5f) / 4;
                for (int c = 0; c < 4; ++c)
                    block.rgba(k)[c] = u;
                const bool hit = (h >> 20 & 7) != 0;
                const SampleChannels& ch = block.channels();
                if (ch.z) block.z(k) = hit ? 1 + u : 0;
                if (ch.n)
                    for (int c = 0; c < 3; ++c)
                        block.n(k)[c] = hit ? (c == 2 ? 1.0f : u) : 0;
                if (ch.m)
                    for (int c = 0; c < 3; ++c)
                        block.m(k)[c] = hit ? u : 0;
                if (ch.tag) block.tag(k) = hit ? static_cast<std::uint32_t>(h >> 32 & 3) + 1 : 0;
                if (ch.user[0]) std::fill_n(block.user(0, k), 4, u);
            }
        }
}

// Nanoseconds per sample to resolve the tile of a plan with rgba and `buffer` (`mode`)
// through `filter`.
double resolve_ns_per_sample(fbtrace::fb::BufferId buffer, fbtrace::fb::Interp mode,
                             const fbtrace::fb::FilterDesc& filter) {
    using namespace fbtrace::fb;
    Plan plan;
    plan.filter = filter;
    plan.user[0] = {true, DataTypeId::kRgbaFp, Interp::kInterpolate, UserContent::kAlbedo};
    plan.request(BufferId::kRgba, Interp::kInterpolate, Precision::k8);
    plan.request(buffer, mode, Precision::kFloat);
    SampleBlock block;
    block.configure(plan.channels(), plan);
    PixelGrid grid;
    fill_resolve_tile(block, grid);
    FrameBufferSet out(plan, kResolveTile, kResolveTile);
    ResolveScratch scratch;
    const Resolver resolver(plan);
    const int reps = 20;
    const auto start = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r)
        resolver.resolve(grid, block, {0, 0, kResolveTile, kResolveTile}, 0, out, scratch);
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return s * 1e9 / (static_cast<double>(reps) * kResolveTile * kResolveTile * kResolveSpp);
}

// Resolve cost per sample for each buffer kind: a synthetic 64×64 tile of 16 samples per pixel
// with varied values, resolved repeatedly; "rgba only" is the baseline every plan contains.
int resolve_costs() {
    using namespace fbtrace::fb;
    struct Kind {
        const char* name;
        BufferId buffer;
        Interp mode;
    };
    const std::vector<Kind> kinds = {
        {"rgba only", BufferId::kRgba, Interp::kInterpolate},
        {"-rgba", BufferId::kRgba, Interp::kLast},
        {"-z", BufferId::kZ, Interp::kLast},
        {"+z", BufferId::kZ, Interp::kInterpolate},
        {"-n", BufferId::kN, Interp::kLast},
        {"+n", BufferId::kN, Interp::kInterpolate},
        {"-m", BufferId::kM, Interp::kLast},
        {"+m", BufferId::kM, Interp::kInterpolate},
        {"-tag", BufferId::kTag, Interp::kLast},
        {"+tag", BufferId::kTag, Interp::kInterpolate},
        {"coverage", BufferId::kCoverage, Interp::kLast},
        {"+fb0 (rgba_fp)", BufferId::kFb0, Interp::kInterpolate},
        {"-fb0 (rgba_fp)", BufferId::kFb0, Interp::kLast},
    };
    std::printf("fbbench --resolve: %dx%d tile, %d samples per pixel, box 1 and gauss 3\n",
                kResolveTile, kResolveTile, kResolveSpp);
    std::printf("%-16s %14s %14s\n", "buffer", "box ns/sample", "gauss ns/sample");
    for (const Kind& kind : kinds) {
        const double box =
            resolve_ns_per_sample(kind.buffer, kind.mode, FilterDesc{FilterKind::kBox, 1, 1});
        const double gauss =
            resolve_ns_per_sample(kind.buffer, kind.mode, FilterDesc{FilterKind::kGauss, 3, 3});
        std::printf("%-16s %14.2f %14.2f\n", kind.name, box, gauss);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    fs::path dir = fs::temp_directory_path() / "fbtrace-bench";
    int threads = 0;
    int repeats = 3;
    bool big = true;
    std::string mode = "throughput";
    std::string only;  // --write --format KW: that format alone
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--dir" && i + 1 < argc) {
            dir = argv[++i];
        } else if (a == "--threads" && i + 1 < argc) {
            threads = std::atoi(argv[++i]);
        } else if (a == "--repeats" && i + 1 < argc) {
            repeats = std::max(1, std::atoi(argv[++i]));
        } else if (a == "--format" && i + 1 < argc) {
            only = argv[++i];
        } else if (a == "--small") {
            big = false;
        } else if (a == "--memory") {
            mode = "memory";
        } else if (a == "--resolve") {
            mode = "resolve";
        } else if (a == "--write") {
            mode = "write";
        } else if (a == "--scaling") {
            mode = "scaling";
        } else if (a == "--startup") {
            mode = "startup";
        } else if (a == "--load") {
            mode = "load";
        } else if (a == "--compress") {
            mode = "compress";
        } else if (a == "--mpi") {
            mode = "mpi";
        } else if (a == "--memory-child" && i + 2 < argc) {
            return memory_child(argv[i + 1], std::atoi(argv[i + 2]));
        } else {
            std::fprintf(stderr,
                         "usage: fbbench [--dir DIR] [--threads N] [--repeats N] [--small]\n"
                         "       fbbench --memory | --resolve | --write [--format KW] | --compress |\n"
                         "               --scaling | --startup | --load | --mpi [--repeats N]\n");
            return 2;
        }
    }
    fs::create_directories(dir);
    if (mode == "memory") return memory(dir, "/proc/self/exe");
    if (mode == "resolve") return resolve_costs();
    if (mode == "write") return fbtrace::tools::write_throughput(dir, repeats, only);
    if (mode == "compress") return fbtrace::tools::compress_table(dir, repeats);
    if (mode == "scaling") return fbtrace::tools::scaling_bench(dir, repeats);
    if (mode == "startup") return fbtrace::bench::startup(dir, "/proc/self/exe", 10 * repeats);
    if (mode == "load") return fbtrace::tools::bench_load(dir, repeats);
    if (mode == "mpi")
        return fbtrace::tools::mpi_bench(
            dir, fs::read_symlink("/proc/self/exe").parent_path(), repeats);
    return throughput(dir, threads, repeats, big);
}
