// Confinement of --safe (docs/security.md): the files a scene reads stay in its own folder
// and the --include folders, the files it writes stay in the output folder. Paths are
// compared by their real paths, so a symbolic link cannot lead out.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fbtrace::render {

/// The real path of `p` as far as it exists (symbolic links resolved), the rest appended.
std::filesystem::path real_path(const std::filesystem::path& p);

/// Whether the real path of `p` lies in (or is) one of `roots` (real paths themselves).
bool inside_any(const std::filesystem::path& p, const std::vector<std::filesystem::path>& roots);

/// The folders a scene at `scene_dir` may read from under --safe: its own and `include_path`,
/// as real paths.
std::vector<std::filesystem::path> read_roots(
    const std::filesystem::path& scene_dir, const std::vector<std::filesystem::path>& include_path);

/// An output statement's file name checked against the output folder `outdir` (empty: the
/// current folder): the name to write (relative, without `..`), or nullopt with `problem`
/// (absolute, leaving the folder by `..` or through a symbolic link, or a link itself).
std::optional<std::string> confined_output(const std::string& file,
                                           const std::filesystem::path& outdir,
                                           std::string& problem);

}  // namespace fbtrace::render
