// fbbench --scaling: the speed-up of all cores over one thread on the 100k bench scene.
#pragma once

#include <filesystem>

namespace fbtrace::tools {

/// Renders the 100k-triangle bench scene lit with every buffer on 1 thread and on every core,
/// alternately, `repeats` times each at 1 and 4 samples per pixel; prints the best times, the
/// ratio and the tile figures. Returns the exit code.
int scaling_bench(const std::filesystem::path& dir, int repeats);

}  // namespace fbtrace::tools
