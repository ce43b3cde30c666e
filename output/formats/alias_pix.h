// Alias PIX (`alias`): writer, reader and sniffer for the registry.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "output/formats/format.h"

namespace fbtrace::output {

/// The largest width or height an Alias PIX header holds (an unsigned short).
inline constexpr int kAliasMaxDimension = 65535;

/// The registry row: rgb as 24-bit Alias PIX.
const FormatDesc& alias_pix_format();
/// Reads 24-bit (rgb) and 8-bit (grey, returned as rgb) Alias PIX.
std::optional<fb::TypedImage> read_alias_pix(std::span<const std::uint8_t> bytes,
                                             const std::string& path, std::string& error);
/// True if `head` starts with a plausible Alias PIX header and first packet.
bool sniff_alias_pix(std::span<const std::uint8_t> head);

}  // namespace fbtrace::output
