// SGI image (`rgb`): writer, reader and sniffer for the registry.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "output/formats/format.h"

namespace fbtrace::output {

/// The largest width or height an SGI header holds (an unsigned short).
inline constexpr int kSgiMaxDimension = 65535;

/// The registry row: rgba, rgb, rgba_16, rgb_16 (and rgbe) as run-length coded SGI.
const FormatDesc& sgi_format();
/// Reads verbatim or run-length SGI of 1 to 4 channels, 8 or 16 bits (grey becomes RGB).
std::optional<fb::TypedImage> read_sgi(std::span<const std::uint8_t> bytes, const std::string& path,
                                       std::string& error);
/// True if `head` starts with an SGI header.
bool sniff_sgi(std::span<const std::uint8_t> head);

}  // namespace fbtrace::output
