// fbbench --startup: the start-up of the tools, each in fresh processes, beside a trivial C
// program's.
#pragma once

#include <filesystem>

namespace fbtrace::bench {

/// Times `runs` fresh processes of each case (fork, exec, wait) in `dir`, the executables
/// found beside `self`; prints best and median ms, the ratio to fbbench-true, peak RSS. 0, or
/// 1 if a case failed to run.
int startup(const std::filesystem::path& dir, const std::filesystem::path& self, int runs);

}  // namespace fbtrace::bench
