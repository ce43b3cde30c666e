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

/// The registry row: rgb, rgba, rgb_16, rgba_16 or rgbe (its bytes as rgba) as tiled,
/// run-length coded Maya IFF; as layers, one colour item and at most one z, stored as ZBUF
/// chunks of 1/depth (0: no hit) beside the colour tiles.
const FormatDesc& maya_iff_format();
/// Channel names of an item: "R" "G" "B" ("A") for colour, "Z" for depth.
std::vector<std::string> maya_iff_channel_names(fb::BufferId buffer, fb::DataTypeId type,
                                                fb::UserContent content, int components);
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
