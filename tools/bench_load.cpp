// fbbench --load: scene load times of the 1M-triangle blob as an OBJ `file` and as a .mi
// trilist (parse, world + BVH build, their total; best of N), and the peak RSS of an fbtrace
// process that loads each and renders 8×8.
#include "tools/bench_load.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "renderer/session.h"
#include "tools/bench_startup.h"
#include "tools/mesh_gen.h"

namespace fbtrace::tools {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kTriangles = 1000000;

// A scene around the blob: `object` is the text that defines object "blob" (a `file` statement
// or an $include of the trilist).
std::string load_scene(const std::string& object) {
    return object +
           "options \"opt\"\n    samples 0 0\nend options\n"
           "light \"key\" \"mib_light_point\" ( \"color\" 1 1 1, \"shadow\" on ) origin 0 0 0 "
           "end light\n"
           "instance \"key_i\" \"key\" transform 1 0 0 0 0 1 0 0 0 0 1 0 -3 -4 -2 1 end "
           "instance\n"
           "material \"red\" \"mib_illum_phong\" ( \"diffuse\" 0.7 0.2 0.2 ) end material\n"
           "camera \"cam\"\n    output \"+rgba\" \"null\" \"rgba\"\n    focal 1\n    aperture 1\n"
           "    aspect 1.3333333\n    resolution 8 8\nend camera\n"
           "instance \"cam_i\" \"cam\" transform 1 0 0 0 0 1 0 0 0 0 1 0 0 -0.2 -2.6 1 end "
           "instance\n"
           "instance \"blob_i\" \"blob\" material \"red\" end instance\n"
           "instgroup \"root\" \"cam_i\" \"key_i\" \"blob_i\" end instgroup\n"
           "render \"root\" \"cam_i\" \"opt\"\n";
}

// The two scenes (meshes written once into `dir`); empty paths after an error.
std::vector<std::pair<std::string, fs::path>> load_scenes(const fs::path& dir) {
    const fs::path obj = dir / "blob1M.obj", mi = dir / "blob1M-trilist.mi";
    std::size_t written = 0;
    std::string error;
    if ((!fs::exists(obj) && !write_blob_obj(obj, kTriangles, written, error)) ||
        (!fs::exists(mi) && !write_blob_mi(mi, "blob", kTriangles, written, error))) {
        std::fprintf(stderr, "fbbench: %s\n", error.c_str());
        return {};
    }
    const fs::path obj_scene = dir / "load-obj.mi", mi_scene = dir / "load-trilist.mi";
    std::ofstream(obj_scene) << load_scene("object \"blob\" file \"" + obj.filename().string() +
                                           "\" end object\n");
    std::ofstream(mi_scene) << load_scene("$include \"" + mi.filename().string() + "\"\n");
    return {{"obj", obj_scene}, {"trilist", mi_scene}};
}

// Peak RSS in MB of `fbtrace ARGS` (the executable beside this one), or -1.
double child_peak_mb(const std::vector<std::string>& args) {
    const fs::path bin = fs::read_symlink("/proc/self/exe").parent_path();
    std::vector<std::string> argv = {(bin / "fbtrace").string()};
    argv.insert(argv.end(), args.begin(), args.end());
    const bench::FreshRun r = bench::run_fresh(bin / "fbbench-true", argv);
    return r.ok ? static_cast<double>(r.peak_kb) / 1024.0 : -1;
}

}  // namespace

int bench_load(const fs::path& dir, int repeats) {
    const auto scenes = load_scenes(dir);
    if (scenes.empty()) return 1;
    std::printf(
        "fbbench --load: 1M-triangle blob, best of %d loads (parse = reading the scene "
        "and its meshes; build = world + Embree BVH)\n",
        repeats);
    std::printf("%-8s %8s %8s %8s %14s\n", "scene", "parse s", "build s", "total s", "peak RSS MB");
    for (const auto& [name, scene] : scenes) {
        double best_parse = 0, best_build = 0, best_total = -1;
        for (int r = 0; r < repeats; ++r) {
            render::SessionOptions options;
            Diagnostics diags;
            render::SessionReport report;
            if (render::run_session(scene, options, diags, &report) != render::ExitCode::kOk ||
                report.frames.empty()) {
                std::fprintf(stderr, "%s", diags.format().c_str());
                return 1;
            }
            const double build = report.frames[0].build_seconds;
            if (best_total < 0 || report.parse_seconds + build < best_total) {
                best_parse = report.parse_seconds;
                best_build = build;
                best_total = best_parse + best_build;
            }
        }
        std::printf("%-8s %8.3f %8.3f %8.3f %14.1f\n", name.c_str(), best_parse, best_build,
                    best_total, child_peak_mb({scene.string(), "--quiet"}));
    }
    std::printf("%-8s %8s %8s %8s %14.1f\n", "--version", "", "", "", child_peak_mb({"--version"}));
    return 0;
}

}  // namespace fbtrace::tools
