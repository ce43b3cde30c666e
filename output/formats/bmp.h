// The Windows BMP writer (`bmp`): RLE8 with a palette when that is lossless, else 24-bit.
#pragma once

#include "output/formats/format.h"

namespace fbtrace::output {

/// The registry's FitsFn: the 32-bit file-size field limits a 24-bit file to 4 GiB.
bool bmp_fits(int width, int height, fb::DataTypeId type, std::string& why);
/// The registry's LayoutFn: the sign of the height (negative: top to bottom) and the
/// compression field.
std::optional<FileLayout> bmp_layout(std::span<const std::uint8_t> bytes);
/// The registry row: an rgb image as BI_RLE8 with a palette if it has at most 256 distinct
/// colours (the only run-length coding BMP has for such images), else uncompressed 24-bit
/// BI_RGB; OpenImageIO reads the files.
const FormatDesc& bmp_format();

}  // namespace fbtrace::output
