// OBJ meshes for `object … file "x.obj"` (SCENE.md "object"), read through tinyobjloader.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "framebuffers/base/diagnostics.h"
#include "renderer/scene_desc.h"

namespace fbtrace::render {

/// Maps an OBJ `usemtl` name to a Mesh material number (Mesh::kInstanceMaterial if none).
using ObjMaterialLookup = std::function<std::int32_t(const std::string&)>;

/// How load_obj reads the text (tests compare the two ways; renders use the defaults).
struct ObjReadSettings {
    std::size_t chunk_bytes = std::size_t(1) << 20;  // chunks of the parallel parse
    bool sequential = false;                         // one tinyobjloader pass, as before
    bool* chunked = nullptr;  // if given: set to whether the chunked parse built the mesh
    /// Larger files are refused before a byte is read; `limit_note` ends that message (how
    /// the limit was set).
    std::uint64_t max_bytes = UINT64_MAX;
    std::string limit_note;
};

/// Loads an OBJ as a triangle mesh: faces triangulated by triangulate_polygon(), vertices
/// made unique per (v, vt, vn) combination. Bad data (index 0 or out of range, NaN or Inf)
/// is reported at the OBJ's path and line; a file that cannot be read is reported at `at`.
std::optional<Mesh> load_obj(const std::filesystem::path& path, const ObjMaterialLookup& material,
                             const SourceLoc& at, Diagnostics& diags,
                             const ObjReadSettings& settings = {});

}  // namespace fbtrace::render
