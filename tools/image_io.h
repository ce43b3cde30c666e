// Image files for the companion tools (fbconvert, fbinfo, fbdiff, fbsheet): read any format the
// registry reads, write any it writes, and choose the type a conversion keeps.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "framebuffers/typed_image.h"
#include "output/formats/format.h"

namespace fbtrace::tools {

/// A file read back: its pixels and the format that read them.
struct LoadedImage {
    fb::TypedImage image;
    const output::FormatDesc* format = nullptr;
};

/// A file read back with every image it holds: one for most formats, every layer of a
/// multi-buffer file (exr). `layout` is what the header says (else the registry row's).
struct LoadedFile {
    const output::FormatDesc* format = nullptr;
    std::uintmax_t file_size = 0;
    output::FileLayout layout;
    bool layered = false;  // the format holds several buffers a file (layer labels meaningful)
    std::vector<output::ImageLayer> layers;
};

/// Reads every image of `path` (format by content, else by extension). On failure returns
/// nullopt with `error` = "path: …".
std::optional<LoadedFile> load_file(const std::filesystem::path& path, std::string& error);

/// Reads every file of `paths` into `out`, in order, printing "TOOL: error: path: …" for each
/// one that cannot be read; false if any could not (the others are still read and kept).
bool load_files(std::span<const std::filesystem::path> paths, std::string_view tool,
                std::vector<LoadedFile>& out);

/// Reads `path` with the format its content (or else its extension) names. On failure
/// returns nullopt with `error` = "path: …".
std::optional<LoadedImage> load_image(const std::filesystem::path& path, std::string& error);

/// Whether fbtrace reads `path` as an image: a format of the registry with a reader, found by
/// the file's first bytes, else by its extension (the folder listings of fbsheet and fbview).
bool is_readable_image(const std::filesystem::path& path);

/// The format named by `path`'s extension (case-insensitive: the registry's look-up), or nullptr.
const output::FormatDesc* format_for_path(const std::filesystem::path& path);

/// Writes `image` to `path` in `format` (a temporary file renamed into place). False with
/// `error` on failure; the target is then untouched.
bool save_image(const std::filesystem::path& path, const output::FormatDesc& format,
                const fb::TypedImage& image, const output::WriteOptions& options,
                std::string& error);

/// The type `format` should hold an image of type `from` in: `from` itself if accepted, else
/// the accepted type of the same kind (colour, alpha, depth, …) that keeps every value —
/// the smallest such — or, if none does, the most precise one; nullopt if the format holds no
/// type of that kind.
std::optional<fb::DataTypeId> best_type(const output::FormatDesc& format, fb::DataTypeId from);

}  // namespace fbtrace::tools
