// Fault points for the fault tests: FBTRACE_FAULT read once, points counted per stage.
#include "output/fault_point.h"

#include <atomic>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace fbtrace::output {
namespace {

constexpr std::string_view kStageNames[] = {"tile", "convert", "write"};

struct FaultPlan {
    bool armed = false;
    bool trace = false;
    int signal = 0;  // SIGKILL or SIGSTOP at point `at` of stage `stage`
    int stage = -1;
    long at = 0;
};

// "kill:write:12" or "stop:tile:3" or "trace"; false if `text` is none of those.
bool read_plan(std::string_view text, FaultPlan& plan) {
    if (text == "trace") {
        plan.trace = true;
        return true;
    }
    const std::size_t a = text.find(':');
    const std::size_t b = a == std::string_view::npos ? a : text.find(':', a + 1);
    if (b == std::string_view::npos) return false;
    const std::string_view action = text.substr(0, a);
    const std::string_view stage = text.substr(a + 1, b - a - 1);
    const std::string_view count = text.substr(b + 1);
    plan.signal = action == "kill" ? SIGKILL : action == "stop" ? SIGSTOP : 0;
    for (int s = 0; s < 3; ++s)
        if (stage == kStageNames[s]) plan.stage = s;
    const auto r = std::from_chars(count.data(), count.data() + count.size(), plan.at);
    return plan.signal != 0 && plan.stage >= 0 && r.ec == std::errc() &&
           r.ptr == count.data() + count.size() && plan.at >= 1;
}

const FaultPlan& plan() {
    static const FaultPlan kPlan = [] {
        FaultPlan p;
        const char* env = std::getenv("FBTRACE_FAULT");
        if (!env || !*env) return p;
        if (!read_plan(env, p)) {
            std::fprintf(stderr,
                         "fbtrace: FBTRACE_FAULT=\"%s\" is not kill:STAGE:N, stop:STAGE:N or "
                         "trace (STAGE tile, convert or write); ignored\n",
                         env);
            return FaultPlan{};
        }
        p.armed = true;
        return p;
    }();
    return kPlan;
}

std::atomic<long> g_counts[3];

}  // namespace

bool faults_armed() {
    return plan().armed;
}

void fault_point(FaultStage stage, std::string_view what) {
    const FaultPlan& p = plan();
    if (!p.armed) return;
    const int s = static_cast<int>(stage);
    const long n = g_counts[s].fetch_add(1, std::memory_order_relaxed) + 1;
    if (p.trace) {
        const std::string line = "fbtrace: fault point " + std::string(kStageNames[s]) + ":" +
                                 std::to_string(n) + " " + std::string(what) + "\n";
        std::fputs(line.c_str(), stderr);
    }
    if (s == p.stage && n == p.at) std::raise(p.signal);
}

}  // namespace fbtrace::output
