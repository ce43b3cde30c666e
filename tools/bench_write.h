// fbbench's write benchmarks: every format's writer beside OpenImageIO's, and the size-vs-time
// table of exr's compressions and png's qualities. Print figures; assert nothing.
#pragma once

#include <filesystem>
#include <string_view>

namespace fbtrace::tools {

/// `fbbench --write`: MB/s of every lasting format's default type at 1920×1080 (Quantel at its
/// frame), with OpenImageIO's writer of the same format and pixels where it has one; `only`:
/// that format alone ("" every one).
int write_throughput(const std::filesystem::path& dir, int repeats, std::string_view only);

/// `fbbench --compress`: file size and write time of exr at each `compress` mode and of png
/// at several `quality` values, 1920×1080, each format's default type.
int compress_table(const std::filesystem::path& dir, int repeats);

}  // namespace fbtrace::tools
