// What the fault tests share: scenes, running build/fbtrace as a child that can be stopped,
// killed or limited, and the files of a folder compared with a clean run's.
#pragma once

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace fbtrace::test {

using Bytes = std::vector<std::uint8_t>;
/// File name → contents.
using Files = std::map<std::string, Bytes>;

/// A lit plane filling a view of `width`×`height`, diffuse `color`, with `outputs` (one
/// statement per line) in the camera. Output statement k (from 0) is on line 9 + k, column 3.
std::string fault_scene(const std::string& outputs, int width, int height,
                        const std::string& color = "0.5 0.6 0.7");

/// How to start fbtrace.
struct Child {
    Child(std::vector<std::string> a, std::string f = {})
        : args(std::move(a)), fault(std::move(f)) {}
    std::vector<std::string> args;     // after build/fbtrace; --quiet is added
    std::string fault;                 // FBTRACE_FAULT (output/fault_point.h), empty for none
    rlim_t file_size = RLIM_INFINITY;  // RLIMIT_FSIZE
    bool lose_dac_override = false;    // as root: folder permissions bind fbtrace as a user's
};

/// How it ended.
struct Ended {
    int exit_code = -1;  // -1 when killed
    int signal = 0;      // the signal that killed it
    std::string err;     // its stderr
};

/// A started fbtrace, its stderr in a file of its own.
class Running {
  public:
    explicit Running(const Child& child);
    ~Running();
    Running(const Running&) = delete;
    Running& operator=(const Running&) = delete;
    /// Waits until it stops at its fault point; false if it ended instead.
    bool wait_stopped();
    void resume();
    /// Waits for the end, resuming it (after `on_stop`) each time it stops.
    Ended wait(const std::function<void()>& on_stop = {});

  private:
    pid_t pid_ = -1;
    std::filesystem::path err_;
    int status_ = 0;
    bool ended_ = false;
};

/// Runs fbtrace to its end.
Ended run_fbtrace(const Child& child, const std::function<void()>& on_stop = {});

/// The regular files of `dir` (not the temporaries) with their contents.
Files read_files(const std::filesystem::path& dir);
/// Names in `dir` that are temporaries of an output file (".LEAF.tmp.…").
std::vector<std::string> temporaries(const std::filesystem::path& dir);

/// One fault point as `FBTRACE_FAULT=trace` prints it.
struct TracePoint {
    std::string stage;  // tile, convert, write
    long n = 0;         // its number within the stage
    std::string step;   // write points: created, wrote, closed, renamed
    std::string file;   // write points: the target's file name
};
/// The points of a traced run, in the order they were passed.
std::vector<TracePoint> trace_points(const std::string& err);

/// True as root (permissions do not stop root without lose_dac_override).
bool running_as_root();

}  // namespace fbtrace::test
