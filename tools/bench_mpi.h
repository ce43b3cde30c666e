// fbbench --mpi: distributed rendering measured and modelled (docs/distributed.md).
#pragma once

#include <filesystem>

namespace fbtrace::tools {

/// The 100k scene, every buffer, 64 samples per pixel at 1920x1080: its tile costs in one
/// process, then `mpirun -np 1` and `-np 2` at one thread per rank alternately, `repeats`
/// times each, and the model's predictions from those figures. `bin` holds fbtrace.
int mpi_bench(const std::filesystem::path& dir, const std::filesystem::path& bin, int repeats);

}  // namespace fbtrace::tools
