// Maya IFF (`iff`): writer, reader and sniffer for the registry.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "output/formats/format.h"

namespace fbtrace::output {

/// The largest width or height tile coordinates hold (unsigned shorts).
inline constexpr int kIffMaxDimension = 65535;

/// Writes rgb, rgba, rgb_16, rgba_16 or rgbe (its bytes as rgba) as tiled, run-length coded
/// Maya IFF.
bool write_maya_iff(const fb::TypedImage& image, const WriteOptions& options, ByteSink& sink);
/// Writes one colour layer (a type write_maya_iff takes) and at most one z layer, stored as
/// ZBUF chunks of 1/depth (0: no hit) beside the colour tiles.
bool write_maya_iff_layers(std::span<const Layer> layers, const WriteOptions& options,
                           ByteSink& sink);
/// Channel names of an item: "R" "G" "B" ("A") for colour, "Z" for depth.
std::vector<std::string> maya_iff_channel_names(fb::BufferId buffer, fb::DataTypeId type,
                                                fb::UserContent content);
/// Reads Maya IFF RGB(A) images, 8 or 16 bits, uncompressed or run-length: the colour.
std::optional<fb::TypedImage> read_maya_iff(std::span<const std::uint8_t> bytes,
                                            const std::string& path, std::string& error);
/// Reads the colour (label "RGBA" or "RGB") and, where the header has flag 4, the depth of
/// the ZBUF chunks (label "Z", type z: 1/value, 0 for no hit).
std::optional<std::vector<ImageLayer>> read_maya_iff_layers(std::span<const std::uint8_t> bytes,
                                                            const std::string& path,
                                                            std::string& error);
/// True if `head` starts with FOR4 … CIMG.
bool sniff_maya_iff(std::span<const std::uint8_t> head);

}  // namespace fbtrace::output
