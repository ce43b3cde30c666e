// Reading a whole text file with a reason on failure (scene files, includes, OBJ meshes).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace fbtrace::render {

/// The file's bytes, or nullopt with `reason` set to the system's explanation.
std::optional<std::string> read_text_file(const std::filesystem::path& path, std::string& reason);

}  // namespace fbtrace::render
