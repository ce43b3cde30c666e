// The .mi scene parser (SCENE.md): scene text in, a checked SceneDesc or diagnostics out.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "framebuffers/base/diagnostics.h"
#include "renderer/limits.h"
#include "renderer/scene_desc.h"

namespace fbtrace::mi {

class IncludeFiles;  // renderer/mi/lexer.h

/// Where `$include` looks after the including file's folder, and the limits of the scene
/// (include depth, sample level, polygon and OBJ size).
struct ParseOptions {
    std::vector<std::filesystem::path> include_path;
    render::Limits limits;
    /// --safe: `$include` and OBJ files only from the scene's folder and `include_path`.
    bool confine = false;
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
