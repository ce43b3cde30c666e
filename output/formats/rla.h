// Wavefront RLA (`rla`) and its older variant RLB (`rlb`): writers, reader and sniffers for the
// registry.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "output/formats/format.h"

namespace fbtrace::output {

/// The largest width or height an RLA or RLB window holds (signed 16-bit coordinates).
inline constexpr int kRlaMaxDimension = 32767;

/// The registry rows: RLA (revision 0xFFFE) and RLB.
const FormatDesc& rla_format();
const FormatDesc& rlb_format();
/// Reads RLA and RLB: 1 or 3 colour channels and an optional matte, 1 to 16 bits or float.
std::optional<fb::TypedImage> read_rla(std::span<const std::uint8_t> bytes, const std::string& path,
                                       std::string& error);
/// True if `head` starts with an RLA header (revision 0xFFFE).
bool sniff_rla(std::span<const std::uint8_t> head);
/// True if `head` starts with a plausible RLB header (no revision field).
bool sniff_rlb(std::span<const std::uint8_t> head);

}  // namespace fbtrace::output
