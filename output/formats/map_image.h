// mental images' memory-mappable image format (`map`): any data type, host byte order, planar
// rows, optional pyramid. The layout is ours (SPEC.md §5); see map_image.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>

#include "output/formats/format.h"

namespace fbtrace::output {

/// The largest width or height a map directory holds (fields are 32-bit; we keep to int).
inline constexpr int kMapMaxDimension = 0x7fffffff;

/// The registry row: any type as a map file; with `options.pyramid` also every pyramid level
/// down to 1 × 1.
const FormatDesc& map_format();
/// Reads level `level` (0 = the full image) of a map file of either byte order.
std::optional<fb::TypedImage> read_map_level(std::span<const std::uint8_t> bytes, int level,
                                             const std::string& path, std::string& error);
/// Reads level 0 (the registry's ReadFn).
std::optional<fb::TypedImage> read_map(std::span<const std::uint8_t> bytes, const std::string& path,
                                       std::string& error);
/// Number of levels in a valid map file (1 without a pyramid), or nullopt with `error` set.
std::optional<int> map_levels(std::span<const std::uint8_t> bytes, const std::string& path,
                              std::string& error);
/// Memory-maps `path` (read-only) and reads level `level` from the mapping.
std::optional<fb::TypedImage> read_map_file(const std::filesystem::path& path, int level,
                                            std::string& error);
/// True if `head` starts with the map magic in either byte order.
bool sniff_map(std::span<const std::uint8_t> head);

}  // namespace fbtrace::output
