// Softimage PICTURE (`pic`) and its depth companion (`Zpic`): writers, readers and sniffers for
// the registry.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "output/formats/format.h"

namespace fbtrace::output {

/// The largest width or height a Softimage header holds (an unsigned short).
inline constexpr int kPicMaxDimension = 65535;
/// The Zpic value of a pixel without a hit (SPEC.md §5).
inline constexpr float kZpicNoHit = -100000.0f;

/// The registry row: rgba (rgb) as Softimage PICTURE, an RGB (and an A) packet, mixed
/// run-length.
const FormatDesc& pic_format();
/// Reads Softimage PICTURE with 8-bit uncompressed, pure or mixed run-length packets.
std::optional<fb::TypedImage> read_pic(std::span<const std::uint8_t> bytes, const std::string& path,
                                       std::string& error);
/// True if `head` starts with a Softimage PICTURE header.
bool sniff_pic(std::span<const std::uint8_t> head);

/// The registry row: z as Zpic, −depth per pixel, kZpicNoHit where depth is 0, top row first.
const FormatDesc& zpic_format();
/// Reads a Zpic whose width and height come from the `.pic` of the same name beside `path`;
/// returns z (depth = −value, 0 where the value is kZpicNoHit).
std::optional<fb::TypedImage> read_zpic(std::span<const std::uint8_t> bytes,
                                        const std::string& path, std::string& error);
/// Always false: a Zpic has no header, it is recognised by its extension.
bool sniff_zpic(std::span<const std::uint8_t> head);

}  // namespace fbtrace::output
