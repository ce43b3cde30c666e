// Maya IFF (`iff`): writer, reader and sniffer for the registry.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "output/formats/format.h"

namespace fbtrace::output {

/// The largest width or height tile coordinates hold (unsigned shorts).
inline constexpr int kIffMaxDimension = 65535;

/// Writes rgb, rgba, rgb_16 or rgba_16 as tiled, run-length coded Maya IFF.
bool write_maya_iff(const fb::TypedImage& image, const WriteOptions& options, ByteSink& sink);
/// Reads Maya IFF RGB(A) images, 8 or 16 bits, uncompressed or run-length (Z is skipped).
std::optional<fb::TypedImage> read_maya_iff(std::span<const std::uint8_t> bytes,
                                            const std::string& path, std::string& error);
/// True if `head` starts with FOR4 … CIMG.
bool sniff_maya_iff(std::span<const std::uint8_t> head);

}  // namespace fbtrace::output
