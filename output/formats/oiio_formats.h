// The formats written through OpenImageIO: jpg, tif, tifu, hdr, ppm, png (and the reader
// shared with the hand-written tga and bmp writers). Their rows and signatures live in the
// executables; their writers and readers in libfbtrace_oiio.so, loaded on first use
// (oiio_module.h).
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

/// True if `head` starts with the format's signature (tga has none: nullptr in the registry).
bool sniff_oiio(OiioFormat f, std::span<const std::uint8_t> head);

/// The module's reader of format `f`, loading the module first; on failure nullopt and
/// `error` = "path: <why the module cannot be loaded>" or the reader's own error.
std::optional<fb::TypedImage> read_through_module(OiioFormat f, std::span<const std::uint8_t> bytes,
                                                  const std::string& path, std::string& error);

/// The registry rows of the formats OpenImageIO writes and reads.
const FormatDesc& jpg_format();
const FormatDesc& tif_format();
const FormatDesc& tifu_format();
const FormatDesc& hdr_format();
const FormatDesc& ppm_format();
const FormatDesc& png_format();

/// read_through_module for the registry's ReadFn.
template <OiioFormat F>
std::optional<fb::TypedImage> read_oiio_image(std::span<const std::uint8_t> bytes,
                                              const std::string& path, std::string& error) {
    return read_through_module(F, bytes, path, error);
}
/// sniff_oiio for the registry's SniffFn.
template <OiioFormat F>
bool sniff_oiio_image(std::span<const std::uint8_t> head) {
    return sniff_oiio(F, head);
}

}  // namespace fbtrace::output
