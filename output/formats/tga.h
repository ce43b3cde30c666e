// The Targa format's writer (`tga`): uncompressed 32-bit true colour, hand-written.
#pragma once

#include "output/formats/format.h"

namespace fbtrace::output {

/// The largest width or height a Targa header holds (an unsigned short).
inline constexpr int kTgaMaxDimension = 65535;

/// The registry's FitsFn: the 32-bit extension offset limits the file to 4 GiB.
bool tga_fits(int width, int height, fb::DataTypeId type, std::string& why);
/// The registry's LayoutFn: the descriptor's origin bit and the image type's compression.
std::optional<FileLayout> tga_layout(std::span<const std::uint8_t> bytes);
/// The registry row: an rgba (rgb, or rgbe-in-RGBA) image as an uncompressed Targa 2.0 file;
/// OpenImageIO reads the files.
const FormatDesc& tga_format();

}  // namespace fbtrace::output
