// fbbench --load: scene load times and peak RSS of the 1M-triangle OBJ and trilist scenes.
#pragma once

#include <filesystem>

namespace fbtrace::tools {

/// Prints parse, build and total (best of `repeats`) and peak RSS for each scene; 0 on success.
int bench_load(const std::filesystem::path& dir, int repeats);

}  // namespace fbtrace::tools
