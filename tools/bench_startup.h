// fbbench --startup: the start-up of the tools, each in fresh processes, beside a trivial C
// program's.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace fbtrace::bench {

/// Times `runs` fresh processes of each case (fork, exec, wait) in `dir`, the executables
/// found beside `self`; prints best and median ms, the ratio to fbbench-true, peak RSS. 0, or
/// 1 if a case failed to run.
int startup(const std::filesystem::path& dir, const std::filesystem::path& self, int runs);

/// Wall time, peak RSS and success of one fresh process.
struct FreshRun {
    double ms = 0;
    long peak_kb = 0;
    bool ok = false;  // it ran and exited 0
};

/// Runs `argv` (argv[0] a path) once, forked by the small launcher `launcher`
/// (build/fbbench-true --spawn: why in tools/bench_true.c), output to /dev/null.
FreshRun run_fresh(const std::filesystem::path& launcher, const std::vector<std::string>& argv);

}  // namespace fbtrace::bench
