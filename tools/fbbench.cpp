// fbbench: render benchmarks — samples and rays per second on generated ~100k and ~1M
// triangle scenes at 640×480 and 1, 4, 16 samples per pixel, full direct-lit with every
// buffer and z/n/tag only, plus parse and BVH build times and a raw-Embree baseline measured
// in the same run. Prints figures; asserts nothing.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "renderer/session.h"
#include "tools/mesh_gen.h"

namespace {

namespace fs = std::filesystem;
using fbtrace::Diagnostics;
using fbtrace::render::ExitCode;
using fbtrace::render::SessionOptions;
using fbtrace::render::SessionReport;

// The bench scene: the blob mesh on a ground plane, a shadowing point light, a camera that
// the blob fills. `outputs` are null-format statements that choose the buffers.
std::string scene_text(const std::string& mesh, const std::string& outputs) {
    return "options \"opt\"\n"
           "    samples 0 0\n"
           "    contrast 0.1 0.1 0.1 0.1\n"
           "    jitter 1\n"
           "    motion on\n"
           "    frame buffer 0 \"+rgba_fp\"\n"
           "    \"fb0 content\" \"albedo\"\n"
           "end options\n"
           "light \"key\" \"mib_light_point\" ( \"color\" 1 1 1, \"shadow\" on ) origin 0 0 0 end "
           "light\n"
           "instance \"key_i\" \"key\" transform 1 0 0 0 0 1 0 0 0 0 1 0 -3 -4 -2 1 end instance\n"
           "material \"red\" \"mib_illum_phong\" ( \"ambient\" 0.05 0.05 0.05, \"ambience\" 1 1 "
           "1,\n"
           "    \"diffuse\" 0.7 0.2 0.2, \"specular\" 0.4 0.4 0.4, \"exponent\" 30 ) end material\n"
           "material \"grey\" \"mib_illum_lambert\" ( \"diffuse\" 0.6 0.6 0.6 ) end material\n"
           "camera \"cam\"\n" +
           outputs +
           "    focal 1\n    aperture 1\n    aspect 1.3333333\n    resolution 640 480\n"
           "end camera\n"
           "instance \"cam_i\" \"cam\" transform 1 0 0 0 0 1 0 0 0 0 1 0 0 -0.2 -2.6 1 end "
           "instance\n"
           "object \"blob\" tag 2 file \"" +
           mesh +
           "\" end object\n"
           "instance \"blob_i\" \"blob\" material \"red\" end instance\n"
           "object \"floor\" tag 1\n"
           "    group\n"
           "        -20 -1.1 20   20 -1.1 20   20 -1.1 -20   -20 -1.1 -20\n"
           "        v 0 v 1 v 2 v 3\n"
           "        c 0 1 2 3\n"
           "    end group\n"
           "end object\n"
           "instance \"floor_i\" \"floor\" material \"grey\" end instance\n"
           "instgroup \"root\" \"cam_i\" \"key_i\" \"blob_i\" \"floor_i\" end instgroup\n"
           "render \"root\" \"cam_i\" \"opt\"\n";
}

const char* kAllBuffers =
    "    output \"+rgba\" \"null\" \"rgba\"\n"
    "    output \"-z\" \"null\" \"z\"\n"
    "    output \"+n\" \"null\" \"n\"\n"
    "    output \"-m\" \"null\" \"m\"\n"
    "    output \"tag\" \"null\" \"tag\"\n"
    "    output \"coverage\" \"null\" \"coverage\"\n"
    "    output \"fb0\" \"null\" \"fb0\"\n";
const char* kZnTag =
    "    output \"z\" \"null\" \"z\"\n"
    "    output \"n\" \"null\" \"n\"\n"
    "    output \"tag\" \"null\" \"tag\"\n";

struct Result {
    bool ok = false;
    SessionReport report;
};

Result run(const fs::path& scene, int level, int threads, int repeats) {
    Result best;
    for (int r = 0; r < repeats; ++r) {
        SessionOptions options;
        options.samples = {level, level};
        options.threads = threads;
        options.measure_raw_embree = true;
        Diagnostics diags;
        SessionReport report;
        if (fbtrace::render::run_session(scene, options, diags, &report) != ExitCode::kOk ||
            report.frames.empty()) {
            std::fprintf(stderr, "%s", diags.format().c_str());
            return best;
        }
        if (!best.ok || report.frames[0].stats.seconds < best.report.frames[0].stats.seconds) {
            best.ok = true;
            best.report = std::move(report);
        }
    }
    return best;
}

}  // namespace

int main(int argc, char** argv) {
    fs::path dir = fs::temp_directory_path() / "fbtrace-bench";
    int threads = 0;
    int repeats = 3;
    bool big = true;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--dir" && i + 1 < argc)
            dir = argv[++i];
        else if (a == "--threads" && i + 1 < argc)
            threads = std::atoi(argv[++i]);
        else if (a == "--repeats" && i + 1 < argc)
            repeats = std::max(1, std::atoi(argv[++i]));
        else if (a == "--small")
            big = false;
        else {
            std::fprintf(stderr,
                         "usage: fbbench [--dir DIR] [--threads N] [--repeats N] [--small]\n");
            return 2;
        }
    }
    fs::create_directories(dir);
    struct Size {
        const char* name;
        std::size_t triangles;
    };
    std::vector<Size> sizes = {{"100k", 100000}};
    if (big) sizes.push_back({"1M", 1000000});

    std::printf("fbbench: 640x480, best of %d runs, %s threads\n", repeats,
                threads ? std::to_string(threads).c_str() : "all");
    std::printf("%-5s %-8s %5s %11s %9s %11s %9s %12s %7s\n", "mesh", "buffers", "spp",
                "Msamples/s", "Mrays/s", "Mprimary/s", "render s", "raw Mrays/s", "ratio");
    for (const Size& size : sizes) {
        const fs::path mesh = dir / ("blob" + std::string(size.name) + ".obj");
        std::size_t written = 0;
        std::string error;
        if (!fs::exists(mesh) &&
            !fbtrace::tools::write_blob_obj(mesh, size.triangles, written, error)) {
            std::fprintf(stderr, "fbbench: %s\n", error.c_str());
            return 1;
        }
        for (const auto& [label, outputs] :
             {std::pair{"all", kAllBuffers}, std::pair{"z,n,tag", kZnTag}}) {
            const fs::path scene = dir / ("bench" + std::string(size.name) + "-" +
                                          (outputs == kAllBuffers ? "all" : "zntag") + ".mi");
            std::ofstream(scene) << scene_text(mesh.filename().string(), outputs);
            for (int level : {0, 1, 2}) {
                Result r = run(scene, level, threads, repeats);
                if (!r.ok) return 1;
                const auto& f = r.report.frames[0];
                const double s = f.stats.seconds;
                const double primary = f.stats.rays.primary / s;
                std::printf("%-5s %-8s %5d %11.2f %9.2f %11.2f %9.4f %12.2f %7.2f\n", size.name,
                            label, 1 << (2 * level), f.stats.final_samples / s / 1e6,
                            (f.stats.rays.primary + f.stats.rays.shadow) / s / 1e6, primary / 1e6,
                            s, f.raw_primary_rays_per_second / 1e6,
                            primary / f.raw_primary_rays_per_second);
                if (level == 0 && outputs == kAllBuffers)
                    std::printf("%-5s parse %.3f s, build (world + BVH) %.3f s, %zu triangles\n",
                                size.name, r.report.parse_seconds, f.build_seconds, size.triangles);
            }
        }
    }
    return 0;
}
