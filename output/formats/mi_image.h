// The mental images image formats (ct, st, vt, wt, zt, nt, mt, tt, bit, ht) for the registry.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "output/formats/format.h"

namespace fbtrace::output {

/// The largest width or height a mental images header holds (an unsigned short).
inline constexpr int kMiMaxDimension = 65535;

/// One mental images format keyword.
enum class MiFormat : std::uint8_t { kCt, kSt, kVt, kWt, kZt, kNt, kMt, kTt, kBit, kHt };

/// Writes `image` as format `f`, the magic number chosen by the image's type.
bool write_mi(MiFormat f, const fb::TypedImage& image, ByteSink& sink);
/// Reads a whole file of format `f`; the image's type is the one its magic number names.
std::optional<fb::TypedImage> read_mi(MiFormat f, std::span<const std::uint8_t> bytes,
                                      const std::string& path, std::string& error);
/// True if `head` starts with a valid header of format `f`.
bool sniff_mi(MiFormat f, std::span<const std::uint8_t> head);

/// write_mi for the registry's WriteFn.
template <MiFormat F>
bool write_mi_image(const fb::TypedImage& image, const WriteOptions&, ByteSink& sink) {
    return write_mi(F, image, sink);
}
/// read_mi for the registry's ReadFn.
template <MiFormat F>
std::optional<fb::TypedImage> read_mi_image(std::span<const std::uint8_t> bytes,
                                            const std::string& path, std::string& error) {
    return read_mi(F, bytes, path, error);
}
/// sniff_mi for the registry's SniffFn.
template <MiFormat F>
bool sniff_mi_image(std::span<const std::uint8_t> head) {
    return sniff_mi(F, head);
}

}  // namespace fbtrace::output
