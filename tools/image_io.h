// Image files for the companion tools (fbconvert, fbinfo, fbdiff, fbsheet): read any format the
// registry reads, write any it writes, and choose the type a conversion keeps.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "framebuffers/typed_image.h"
#include "output/formats/format.h"

namespace fbtrace::tools {

/// A file read back: its pixels and the format that read them.
struct LoadedImage {
    fb::TypedImage image;
    const output::FormatDesc* format = nullptr;
};

/// Reads `path` with the format its content (or else its extension) names. On failure
/// returns nullopt with `error` = "path: …".
std::optional<LoadedImage> load_image(const std::filesystem::path& path, std::string& error);

/// The format named by `path`'s extension, or nullptr.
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
