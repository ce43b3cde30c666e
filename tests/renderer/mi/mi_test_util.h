// Helpers of the .mi parser tests: parsing files and text, picking error lines.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "renderer/mi/parser.h"
#include "tests/support/test_support.h"

namespace fbtrace::mi::test_util {

/// tests/renderer/mi/<sub>/<name> in the source tree.
inline std::filesystem::path data_path(const std::string& sub, const std::string& name) {
    return test::source_dir() / "tests" / "renderer" / "mi" / sub / name;
}

/// Parses text as the file "t.mi" in `dir`.
inline std::optional<render::SceneDesc> parse(const std::string& text, Diagnostics& diags,
                                              const std::filesystem::path& dir = {}) {
    return parse_scene_text(text, "t.mi", dir, ParseOptions{}, diags);
}

/// The error lines of the diagnostics, as formatted.
inline std::vector<std::string> errors(const Diagnostics& diags) {
    std::vector<std::string> out;
    const std::string all = diags.format();
    std::size_t start = 0;
    while (start < all.size()) {
        std::size_t end = all.find('\n', start);
        if (end == std::string::npos) end = all.size();
        const std::string line = all.substr(start, end - start);
        if (line.find(": error: ") != std::string::npos) out.push_back(line);
        start = end + 1;
    }
    return out;
}

}  // namespace fbtrace::mi::test_util
