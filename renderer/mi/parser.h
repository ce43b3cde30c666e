// The .mi scene parser (SCENE.md): scene text in, a checked SceneDesc or diagnostics out.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "framebuffers/base/diagnostics.h"
#include "renderer/scene_desc.h"

namespace fbtrace::mi {

class IncludeFiles;  // renderer/mi/lexer.h

/// Where `$include` looks after the including file's folder, and how deep includes may nest.
struct ParseOptions {
    std::vector<std::filesystem::path> include_path;
    int max_include_depth = 32;
    const IncludeFiles* include_files = nullptr;  // nullptr: includes come from disk
};

/// Parses a scene file; nullopt if any error was reported (all errors collected, not just the
/// first).
std::optional<render::SceneDesc> parse_scene_file(const std::filesystem::path& path,
                                                  const ParseOptions& options, Diagnostics& diags);

/// Same for text in memory; `name` is used in messages and relative paths resolve against
/// `base_dir`.
std::optional<render::SceneDesc> parse_scene_text(std::string_view text, const std::string& name,
                                                  const std::filesystem::path& base_dir,
                                                  const ParseOptions& options, Diagnostics& diags);

}  // namespace fbtrace::mi
