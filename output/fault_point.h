// Fault points: places where the fault tests (tests/faults) stop or kill fbtrace, chosen by the
// environment variable FBTRACE_FAULT. Without it every point is a test of one cached bool.
#pragma once

#include <string_view>

namespace fbtrace::output {

/// What a fault point marks. Each stage counts its own points, from 1, in the order the
/// process reaches them (with --threads 1 the same order every run).
enum class FaultStage {
    kTile,     // a rendered tile is in the frame buffers
    kConvert,  // a plane has been converted for the files that take it
    kWrite,    // a file sink step: temporary created, a block written, closed, renamed
};

/// Passes fault point `stage` (`what` names it in a trace, e.g. "flush /out/a.exr").
/// FBTRACE_FAULT, read once:
///   kill:STAGE:N  raise SIGKILL at the N-th point of STAGE (tile, convert, write)
///   stop:STAGE:N  raise SIGSTOP there, and carry on after SIGCONT
///   trace         print every point to stderr ("fbtrace: fault point write:3 flush PATH")
/// These exist for the fault tests and docs/reliability.md's fault matrix; nothing else sets
/// the variable, and a value that does not read is reported once and ignored.
void fault_point(FaultStage stage, std::string_view what = {});

/// True when FBTRACE_FAULT is set (callers skip building `what` otherwise).
bool faults_armed();

}  // namespace fbtrace::output
