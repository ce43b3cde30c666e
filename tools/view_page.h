// fbview's page: the image files of a render (and its samples file) as the JSON the page's
// script reads (docs/fbview.md, "The page's data"), embedded in tools/fbview/page.html.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "framebuffers/sample_file.h"
#include "tools/image_io.h"

namespace fbtrace::tools {

/// An image file to show: its name on the page (relative to the render's folder) and what
/// was read from it.
struct ViewFile {
    std::string name;
    LoadedFile file;
};

/// The page's JSON: `files` grouped by the frames of `frames` that wrote them (by their file
/// statements), the rest in a group "files" per image size. nullopt with `error` when an
/// image cannot be drawn or encoded.
std::optional<std::string> view_json(const std::string& title, const std::string& command,
                                     const std::vector<ViewFile>& files,
                                     const std::vector<fb::SampleFrame>& frames,
                                     std::string& error);

/// The page: the template with its data line replaced by `json` in a script element.
std::string view_page(const std::string& json);

}  // namespace fbtrace::tools
