// Helpers shared by the hand-written format files: bounds-checked reads of a file's bytes with
// readers' error messages ("path: offset N: what is wrong"), and writers' size checks.
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

#include "framebuffers/base/checked.h"
#include "framebuffers/typed_image.h"
#include "output/byte_sink.h"
#include "output/message.h"

namespace fbtrace::output {

/// Concatenates text and integers into a message: cat("row ", 3, " of ", 5).
template <typename... Parts>
std::string cat(const Parts&... parts) {
    std::string s;
    const auto add = [&s](const auto& part) {
        using P = std::decay_t<decltype(part)>;
        if constexpr (std::is_integral_v<P> && !std::is_same_v<P, char>)
            s += std::to_string(part);
        else
            s += part;
    };
    (add(parts), ...);
    return s;
}

/// What ByteReader::fail() returns once the error is set: converts to false for helpers that
/// return bool and to nullopt for readers, so every failure is `return in.fail(...)`.
struct ReadFailure {
    operator bool() const { return false; }
    template <typename T>
    operator std::optional<T>() const {
        return std::nullopt;
    }
};

/// A whole file's bytes. Reads take offsets the caller has checked with has(); fail() and
/// truncated() set the reader's error.
class ByteReader {
  public:
    ByteReader(std::span<const std::uint8_t> bytes, const std::string& path, std::string& error)
        : bytes_(bytes), path_(path), error_(error) {}

    std::size_t size() const { return bytes_.size(); }
    /// True if bytes [at, at + n) are in the file.
    bool has(std::size_t at, std::size_t n) const {
        return at <= bytes_.size() && n <= bytes_.size() - at;
    }
    std::uint8_t u8(std::size_t at) const { return bytes_[at]; }
    std::uint16_t u16_be(std::size_t at) const {
        return static_cast<std::uint16_t>(bytes_[at] << 8 | bytes_[at + 1]);
    }
    std::int16_t i16_be(std::size_t at) const { return static_cast<std::int16_t>(u16_be(at)); }
    std::uint32_t u32_be(std::size_t at) const {
        return static_cast<std::uint32_t>(u16_be(at)) << 16 | u16_be(at + 2);
    }
    std::uint32_t u32_le(std::size_t at) const {
        return static_cast<std::uint32_t>(bytes_[at]) |
               static_cast<std::uint32_t>(bytes_[at + 1]) << 8 |
               static_cast<std::uint32_t>(bytes_[at + 2]) << 16 |
               static_cast<std::uint32_t>(bytes_[at + 3]) << 24;
    }
    float f32_be(std::size_t at) const { return std::bit_cast<float>(u32_be(at)); }
    /// Bytes [at, at + n), which the caller has checked.
    std::span<const std::uint8_t> span(std::size_t at, std::size_t n) const {
        return bytes_.subspan(at, n);
    }

    /// Sets the error to "path: offset N: what".
    ReadFailure fail(std::size_t offset, std::string_view what) const {
        error_ = path_;
        error_ += ": offset ";
        error_ += std::to_string(offset);
        error_ += ": ";
        error_ += what;
        return {};
    }
    /// fail() at the end of the file: "file truncated: <what> needs bytes A to B, the file has N".
    ReadFailure truncated(std::size_t at, std::size_t n, std::string_view what) const {
        return fail(std::min(at, bytes_.size()),
                    cat("file truncated: ", what, " needs bytes ", at, " to ", at + n,
                        ", the file has ", bytes_.size()));
    }

  private:
    std::span<const std::uint8_t> bytes_;
    const std::string& path_;
    std::string& error_;
};

/// The largest image the hand-written readers decode (16384 x 16384 RGBA 8-bit): run-length
/// files can be tiny and still claim huge sizes, so no reader allocates more than this.
inline constexpr std::size_t kMaxDecodedBytes = std::size_t{1} << 30;

/// True if width x height pixels of `type` (both at least 1) fit kMaxDecodedBytes; otherwise
/// sets the reader's error at `offset` (where the dimensions are) and returns false.
inline bool check_read_size(const ByteReader& in, std::size_t offset, std::int64_t width,
                            std::int64_t height, fb::DataTypeId type) {
    if (width < 1 || height < 1) {
        return in.fail(offset,
                       cat("image of ", width, " x ", height, " pixels: both must be at least 1"));
    }
    const fb::DataTypeDesc& d = fb::data_type(type);
    const std::optional<std::size_t> pixels =
        checked_mul(static_cast<std::size_t>(width), static_cast<std::size_t>(height));
    const std::optional<std::size_t> bytes =
        pixels
            ? checked_mul(*pixels, static_cast<std::size_t>(d.components) *
                                       static_cast<std::size_t>(fb::component_bytes(d.component)))
            : pixels;
    if (!bytes || *bytes > kMaxDecodedBytes) {
        return in.fail(
            offset, cat("image of ", width, " x ", height, " pixels of type ", in_quotes(d.name),
                        " is larger than the readers' limit of ", kMaxDecodedBytes >> 20, " MiB"));
    }
    return true;
}

/// Checks that `image` has `type`-consistent storage and a size of 1 to max_width x 1 to
/// max_height pixels; otherwise fails `sink` with a message naming `keyword` and `limit`
/// ("... holds 1 to 32767 pixels in each direction") and returns false.
inline bool check_write_size(const fb::TypedImage& image, std::string_view keyword, int max_width,
                             int max_height, std::string_view limit, ByteSink& sink) {
    if (image.width < 1 || image.height < 1 || image.width > max_width ||
        image.height > max_height) {
        sink.fail(cat("cannot write a ", image.width, " x ", image.height, " image as ",
                      in_quotes(keyword), ": ", limit));
        return false;
    }
    const std::optional<std::size_t> values =
        checked_image_size(image.width, image.height, static_cast<std::size_t>(image.components()));
    const std::optional<std::size_t> bytes =
        values
            ? checked_mul(*values, static_cast<std::size_t>(fb::component_bytes(image.component())))
            : values;
    if (!bytes || *bytes != image.bytes.size()) {
        sink.fail("internal error: the image's pixel buffer does not match its size");
        return false;
    }
    return true;
}

/// Component `c` of the pixels [x0, x0 + n) of row `y` as unsigned integers (the bits of 8-,
/// 16- and 32-bit components, floats included): the writers' bulk form of uint_at().
template <typename T>
void gather_channel(const fb::TypedImage& image, int y, int c, int x0, std::size_t n, T* out) {
    const std::size_t size = static_cast<std::size_t>(fb::component_bytes(image.component()));
    const std::size_t stride = static_cast<std::size_t>(image.components()) * size;
    const std::uint8_t* const first = image.bytes.data() + image.value_index(x0, y, c) * size;
    // By value: a store through a byte `out` may alias anything captured by reference, so GCC
    // would reload the pointer, the stride and the count after every value.
    const auto load = [first, stride, n, out]<typename V>(V) {
        const std::uint8_t* at = first;
        for (std::size_t x = 0; x < n; ++x, at += stride) {
            V v;
            std::memcpy(&v, at, sizeof v);
            out[x] = static_cast<T>(v);
        }
    };
    if (size == 1)
        load(std::uint8_t{});
    else if (size == 2)
        load(std::uint16_t{});
    else
        load(std::uint32_t{});
}

/// Scales an integer of `bits` bits (1 to 16) to 8 or 16 bits (`out_bits`), rounding to
/// nearest; values above the largest one of `bits` bits are clamped to it.
inline std::uint32_t rescale_bits(std::uint32_t v, int bits, int out_bits) {
    const std::uint32_t in_max = (1u << bits) - 1u;
    const std::uint32_t out_max = (1u << out_bits) - 1u;
    if (v > in_max) v = in_max;
    if (bits == out_bits) return v;
    return (v * out_max + in_max / 2u) / in_max;
}

}  // namespace fbtrace::output
