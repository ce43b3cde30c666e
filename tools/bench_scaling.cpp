// fbbench --scaling: 1 thread against every core, alternately in one run so that both see the
// same machine load; the best of each counts.
#include "tools/bench_scaling.h"

#include <tbb/info.h>

#include <algorithm>
#include <cstdio>

#include "renderer/session.h"
#include "tools/bench_scene.h"

namespace fbtrace::tools {
namespace {

// The best render of one setting so far.
struct Best {
    double seconds = 1e30;
    render::FrameStats stats;
};

// One render of `scene` at `level` on `threads` (0: every core) into `best`; false on failure.
bool render_once(const std::filesystem::path& scene, int level, int threads, Best& best) {
    render::SessionOptions options;
    options.samples = {level, level};
    options.threads = threads;
    render::SessionReport report;
    if (!render_report(scene, options, report)) return false;
    const render::FrameStats& stats = report.frames[0].stats;
    if (stats.seconds < best.seconds) best = {stats.seconds, stats};
    return true;
}

}  // namespace

int scaling_bench(const std::filesystem::path& dir, int repeats) {
    const std::filesystem::path scene = make_scene(dir, "100k", 100000, kAllBuffers, "all");
    const int cores = tbb::info::default_concurrency();
    std::printf(
        "fbbench --scaling: 100k triangles, 640x480, lit, every buffer; 1 thread and %d "
        "(every core) alternately, best of %d\n",
        cores, repeats);
    std::printf("%4s %10s %10s %7s %6s %12s %12s\n", "spp", "1 thread s", "all s", "ratio", "tiles",
                "mean tile ms", "max tile ms");
    for (int level : {0, 1}) {
        Best one, all;
        for (int r = 0; r < repeats; ++r)
            if (!render_once(scene, level, 1, one) || !render_once(scene, level, 0, all)) return 1;
        const render::FrameStats& s = one.stats;
        std::printf("%4d %10.4f %10.4f %7.2f %6d %12.3f %12.3f\n", 1 << (2 * level), one.seconds,
                    all.seconds, one.seconds / all.seconds, s.tiles,
                    s.tiles ? 1e3 * s.tile_seconds / s.tiles : 0.0, 1e3 * s.longest_tile_seconds);
    }
    return 0;
}

}  // namespace fbtrace::tools
