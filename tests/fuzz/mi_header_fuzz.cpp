// Fuzz target `mi_header`: the mental images image header and rows (output/formats/mi_image.cpp)
// through every one of its readers, ct to ht, and their content signatures
// (docs/reliability.md "Fuzzing"). Input: the file's bytes.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "output/formats/format.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::span<const std::uint8_t> bytes(data, size);
    for (const std::string_view keyword :
         {"ct", "st", "vt", "wt", "zt", "nt", "mt", "tt", "bit", "ht"}) {
        const fbtrace::output::FormatDesc* f = fbtrace::output::find_format(keyword);
        if (!f) __builtin_trap();  // the registry lost a mental images row
        std::string error;
        const bool recognised = f->sniff(bytes);
        const auto image = f->read(bytes, "input." + std::string(keyword), error);
        // A refused file says why; one the signature takes is not refused for its magic.
        if (!image && error.empty()) __builtin_trap();
        if (recognised && !image && error.find("magic") != std::string::npos) __builtin_trap();
    }
    return 0;
}
