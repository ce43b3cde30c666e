// The benchmarks' generated scene (fbbench and its modes): the blob mesh of mesh_gen on a
// ground plane, a shadowing point light, a camera that the blob fills, at 640x480.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "renderer/session.h"

namespace fbtrace::tools {

/// The scene's .mi text reading the OBJ `mesh`, with `outputs` as the camera's statements.
std::string scene_text(const std::string& mesh, const std::string& outputs);

/// Null-format statements computing every buffer (lit).
extern const char* const kAllBuffers;
/// Null-format statements computing z, n and tag only.
extern const char* const kZnTag;

/// Writes the mesh of `triangles` (once) and a scene using it into `dir`; returns the scene's
/// path. Exits the process if the mesh cannot be written (benchmarks only).
std::filesystem::path make_scene(const std::filesystem::path& dir, const char* size_name,
                                 std::size_t triangles, const char* outputs, const char* tag);

/// Renders `scene` in this process into `report`; false (after printing the messages) if the
/// render failed or made no frame.
bool render_report(const std::filesystem::path& scene, const render::SessionOptions& options,
                   render::SessionReport& report);

}  // namespace fbtrace::tools
