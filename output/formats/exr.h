// OpenEXR (`exr`): one or several buffers in one file, with the channel names compositors
// expect and metadata stating each buffer's convention. The row, names and signature live in
// the executables; the writer and reader (through OpenImageIO) in libfbtrace_oiio.so.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "output/formats/format.h"

namespace fbtrace::output {

/// The `compress` keywords exr accepts, the default ("piz") first.
const std::vector<std::string_view>& exr_compress_modes();

/// The channels one item gets (the registry's ChannelNamesFn): R G B A for colour, A, Y, Z,
/// N.X N.Y N.Z, motion.X motion.Y motion.Z, tag, coverage; user buffers by content name
/// ("albedo.R" ..., a scalar as the bare name; content "material" as "fbN"); Cryptomatte
/// layers as the specification names them: CryptoObject00.R (rank 0's id), .G (its coverage),
/// .B .A (rank 1), CryptoObject01.R ..., for `components` / 2 ranks.
std::vector<std::string> exr_channel_names(fb::BufferId buffer, fb::DataTypeId type,
                                           fb::UserContent content, int components = 0);

/// The registry row: every layer into one scanline OpenEXR file (one image alone is the only
/// layer, named after its type's main buffer).
const FormatDesc& exr_format();

/// One layer of an OpenEXR file as read back.
using ExrLayer = ImageLayer;

/// True if `head` starts with OpenEXR's magic 76 2F 31 01.
bool sniff_exr(std::span<const std::uint8_t> head);

}  // namespace fbtrace::output
