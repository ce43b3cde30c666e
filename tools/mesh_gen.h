// Procedural test meshes for benchmarks and hard cases, written as Wavefront OBJ or as a .mi
// object holding a trilist.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace fbtrace::tools {

/// A bumpy sphere of radius about 1 centred at the origin with smooth vertex normals and
/// at least `triangles` triangles (a latitude/longitude grid). Returns false and sets `error`
/// if the file cannot be written; `written` receives the exact triangle count.
bool write_blob_obj(const std::filesystem::path& path, std::size_t triangles, std::size_t& written,
                    std::string& error);

/// The same blob as a .mi file holding `object "<object>"` with one `trilist` (p n t 2 per
/// vertex, the same vertices and triangles as the OBJ); `written` receives the triangle count.
bool write_blob_mi(const std::filesystem::path& path, const std::string& object,
                   std::size_t triangles, std::size_t& written, std::string& error);

}  // namespace fbtrace::tools
