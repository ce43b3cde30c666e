// The formats written through OpenImageIO: jpg, tif, tifu, hdr, ppm, png (and the reader
// shared with the hand-written tga and bmp writers).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "output/formats/format.h"

namespace fbtrace::output {

/// One format written through OpenImageIO.
enum class OiioFormat : std::uint8_t { kJpg, kTif, kTifu, kHdr, kPpm, kPng, kTga, kBmp };

/// The largest width or height libjpeg accepts (JPEG_MAX_DIMENSION).
inline constexpr int kJpegMaxDimension = 65500;

/// Reads a whole file of format `f`: 8-bit, 16-bit, half or float RGB or RGBA as stored (grey
/// becomes RGB); hdr gives rgbe.
std::optional<fb::TypedImage> read_oiio(OiioFormat f, std::span<const std::uint8_t> bytes,
                                        const std::string& path, std::string& error);
/// True if `head` starts with the format's signature (tga has none: nullptr in the registry).
bool sniff_oiio(OiioFormat f, std::span<const std::uint8_t> head);

/// The registry's LayoutFn for TIFF: the Orientation tag (1, 2: rows from the top; 3, 4: from
/// the bottom) and the Compression tag; nullopt for transposed orientations or unreadable
/// headers.
std::optional<FileLayout> tiff_layout(std::span<const std::uint8_t> bytes);

/// The registry rows of the formats OpenImageIO writes and reads.
const FormatDesc& jpg_format();
const FormatDesc& tif_format();
const FormatDesc& tifu_format();
const FormatDesc& hdr_format();
const FormatDesc& ppm_format();
const FormatDesc& png_format();

/// read_oiio for the registry's ReadFn.
template <OiioFormat F>
std::optional<fb::TypedImage> read_oiio_image(std::span<const std::uint8_t> bytes,
                                              const std::string& path, std::string& error) {
    return read_oiio(F, bytes, path, error);
}
/// sniff_oiio for the registry's SniffFn.
template <OiioFormat F>
bool sniff_oiio_image(std::span<const std::uint8_t> head) {
    return sniff_oiio(F, head);
}

}  // namespace fbtrace::output
