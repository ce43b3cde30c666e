// Abekas / Quantel YUV frames (`qntpal`, `qntntsc`): writers, reader and sniffer for the
// registry.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "output/formats/format.h"

namespace fbtrace::output {

/// The one frame size of each standard.
inline constexpr int kQuantelWidth = 720;
inline constexpr int kQuantelPalHeight = 576;
inline constexpr int kQuantelNtscHeight = 486;

/// The registry rows: a 720 x 576 rgb image as a PAL frame, a 720 x 486 one as an NTSC frame;
/// any other size is refused.
const FormatDesc& qntpal_format();
const FormatDesc& qntntsc_format();
/// Reads a PAL or an NTSC frame (told apart by the file's size) as rgb.
std::optional<fb::TypedImage> read_quantel(std::span<const std::uint8_t> bytes,
                                           const std::string& path, std::string& error);
/// Validation before rendering: only a 720 x 576 (PAL) or 720 x 486 (NTSC) image fits.
bool qntpal_fits(int width, int height, fb::DataTypeId type, std::string& why);
bool qntntsc_fits(int width, int height, fb::DataTypeId type, std::string& why);
/// Always false: the frames have no header, they are recognised by their extension.
bool sniff_quantel(std::span<const std::uint8_t> head);

}  // namespace fbtrace::output
