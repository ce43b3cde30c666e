// What the scene targets do with a scene's messages: format them, as a user would see them, and
// with FBTRACE_FUZZ_PRINT=1 print them (to see what a reproducer does: tools/fuzz --replay).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "framebuffers/base/diagnostics.h"

namespace fbtrace::fuzz {

inline void report(const Diagnostics& diags) {
    static const bool print = [] {
        const char* v = std::getenv("FBTRACE_FUZZ_PRINT");
        return v && std::string_view(v) == "1";
    }();
    const std::string messages = diags.format();
    if (print) std::fprintf(stderr, "%s", messages.c_str());
}

}  // namespace fbtrace::fuzz
