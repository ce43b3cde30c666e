// Fuzz target `samples`: the samples file of `fbtrace --keep-samples` (framebuffers/
// sample_file.cpp), which fbview reads from wherever a user points it (docs/samples-file.md,
// docs/reliability.md "Fuzzing"). Input: the file's bytes. A file the reader takes is resolved
// again with its own plan, as fbview does, when its frame is small enough to keep the run fast.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "framebuffers/sample_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::string error;
    const auto frames =
        fbtrace::fb::parse_sample_file(std::span<const std::uint8_t>(data, size), "in", error);
    if (!frames) {
        if (error.rfind("in: offset ", 0) != 0) __builtin_trap();  // a refusal says where
        return 0;
    }
    for (const fbtrace::fb::SampleFrame& f : *frames) {
        const long pixels = static_cast<long>(f.info.width) * f.info.height;
        if (pixels > 4096 || f.info.pad > 64) continue;
        (void)fbtrace::fb::resolve_samples(f, f.info.plan);
    }
    return 0;
}
