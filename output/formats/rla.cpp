// Wavefront RLA (`rla`, 8-bit, 16-bit and floating-point RGBA or RGB) and RLB (`rlb`, the older
// header, 8-bit RGBA), rgbe as its four bytes in 8-bit colour and matte, and a reader of both.
//
// Format reference: Wavefront Technologies, "RLA image file format" (the `rla_header.h` and
// `rlb_header.h` structures of Wavefront's TAV, as reproduced in the Utah Raster Toolkit's
// `rletorla`); layout facts in FORMATS.md "Wavefront RLA and RLB". Big-endian; 740-byte header.
//
//   offset  size  RLA field                RLB field              value written
//   0       8     window l, r, b, t (i16)  same                   0, W−1, 0, H−1
//   8       8     active window            same                   0, W−1, 0, H−1
//   16      2     frame                    same                   1
//   18      2     colour channel type      storage type           0 (bytes), 4 (floats)
//   20      2     colour channels          same                   3
//   22      2     matte channels           same                   1 (0 for rgb types)
//   24      2     aux channels             same                   0
//   26      2     revision                 aux mask               0xFFFE (RLA), 0 (RLB)
//   28      16    gamma                    same                   zero (unknown)
//   44      96    r, g, b, white chroma    same                   zero
//   140     4     job number               same                   0
//   144     256   file name, description   same                   zero
//   400     64    program                  same                   "fbtrace"
//   464     112   machine, user, date,     same                   zero
//                 aspect
//   572     8     aspect ratio             same                   zero
//   580     32    colour channel format    channel format         "rgb"
//   612     2     field rendered           same                   0
//   614     12    time                     filter type, magic ... 0
//   626     32    filter                   ...                    zero
//   658     2     colour bits              (spare, zero)          8, 16 or 32 (RLA)
//   660     2     matte type               (spare)                0 or 4 (RLA; 0 for rgb)
//   662     2     matte bits               (spare)                8, 16 or 32 (RLA; 0 for rgb)
//   664     4     aux type, aux bits       (spare)                0
//   668     68    aux format, reserved     (spare)                zero
//   736     4     next image offset        (spare)                0
//   740     4·H   scanline offsets (i32), bottom scanline first
//
// Each scanline: per channel (R, G, B, then the matte) a u16 byte count and the channel's
// run-length bytes; a channel wider than 8 bits codes each byte plane, most significant first,
// back to back. Run-length: a signed count byte c; c ≥ 0: the next byte repeats c + 1 times;
// c < 0: −c bytes follow as they are. Float channels (type 4) are raw little-endian floats, as
// in real files (samples: ginsu_rgb_ncf.rla) and OpenImageIO's reader; rgba_fp is ours beyond
// the seed's table, so that float RLA files convert back to RLA without loss.
#include "output/formats/rla.h"

#include <array>
#include <bit>
#include <cstring>
#include <vector>

#include "output/formats/format_io.h"
#include "output/formats/rle.h"

namespace fbtrace::output {
namespace {

using fb::DataTypeId;

constexpr std::size_t kHeaderSize = 740;
constexpr std::uint16_t kRevision = 0xfffe;
constexpr std::size_t kMaxPacket = 128;
constexpr int kFloatType = 4;

using Header = std::array<std::uint8_t, kHeaderSize>;

void set_i16(Header& h, std::size_t at, int v) {
    h[at] = static_cast<std::uint8_t>(static_cast<unsigned>(v) >> 8);
    h[at + 1] = static_cast<std::uint8_t>(v);
}

void set_text(Header& h, std::size_t at, std::string_view s) {
    std::memcpy(h.data() + at, s.data(), s.size());
}

/// Appends one byte plane of `n` values, run-length coded.
void encode_plane(const std::vector<std::uint8_t>& plane, std::vector<RlePacket>& packets,
                  std::vector<std::uint8_t>& out) {
    plan_rle_values(plane.data(), plane.size(), kMaxPacket, kMaxPacket, packets);
    for (const RlePacket& p : packets) {
        if (p.run) {
            out.push_back(static_cast<std::uint8_t>(p.length - 1));
            out.push_back(plane[p.start]);
            continue;
        }
        out.push_back(static_cast<std::uint8_t>(256 - p.length));
        out.insert(out.end(), plane.begin() + static_cast<std::ptrdiff_t>(p.start),
                   plane.begin() + static_cast<std::ptrdiff_t>(p.start + p.length));
    }
}

/// What one scanline's encoder reuses from row to row.
struct Scratch {
    std::vector<std::uint32_t> values;
    std::vector<std::uint8_t> plane;
    std::vector<RlePacket> packets;
};

/// Appends one channel of row `y` as its record's bytes: raw little-endian floats, or each
/// byte plane of the integers, most significant first, run-length coded.
void encode_channel(const fb::TypedImage& image, int y, int c, Scratch& s,
                    std::vector<std::uint8_t>& record) {
    const std::size_t w = static_cast<std::size_t>(image.width);
    s.plane.resize(w);
    if (fb::component_bytes(image.component()) == 1) {
        gather_channel(image, y, c, 0, w, s.plane.data());
        encode_plane(s.plane, s.packets, record);
        return;
    }
    s.values.resize(w);
    gather_channel(image, y, c, 0, w, s.values.data());
    if (image.component() == fb::ComponentType::kFloat) {
        for (std::uint32_t bits : s.values)
            for (int b = 0; b < 4; ++b)
                record.push_back(static_cast<std::uint8_t>(bits >> (8 * b)));
        return;
    }
    for (int p = fb::component_bytes(image.component()) - 1; p >= 0; --p) {
        for (std::size_t x = 0; x < w; ++x)
            s.plane[x] = static_cast<std::uint8_t>(s.values[x] >> (8 * p));
        encode_plane(s.plane, s.packets, record);
    }
}

/// Scanline `y`: each channel's u16 byte count and record. False with `error` set if a record
/// passes what its count holds.
bool encode_scanline(const fb::TypedImage& image, int y, std::string_view keyword, Scratch& s,
                     std::vector<std::uint8_t>& out, std::string& error) {
    // Room for the raw row and the counts: most rows then code without a reallocation.
    out.reserve(image.bytes.size() / static_cast<std::size_t>(image.height) +
                4 * static_cast<std::size_t>(image.components()));
    for (int c = 0; c < image.components(); ++c) {
        // The record goes straight after its byte count, which is filled in once known.
        const std::size_t count_at = out.size();
        out.resize(count_at + 2);
        encode_channel(image, y, c, s, out);
        const std::size_t size = out.size() - count_at - 2;
        if (size > 0xffff) {
            error = cat("cannot write the image as ", in_quotes(keyword), ": scanline ", y,
                        " channel ", c, " codes to ", size,
                        " bytes, more than the 65535 its length field holds");
            return false;
        }
        out[count_at] = static_cast<std::uint8_t>(size >> 8);
        out[count_at + 1] = static_cast<std::uint8_t>(size);
    }
    return true;
}

/// Writes `image` (rgb or rgba, 8-bit, 16-bit or float) with `header`'s first 740 bytes.
/// Scanlines are coded in parallel, each into its own buffer; the offset table then places
/// them in order.
bool write_family(const fb::TypedImage& image, const Header& header, std::string_view keyword,
                  ByteSink& sink) {
    if (!check_write_size(image, keyword, kRlaMaxDimension, kRlaMaxDimension,
                          "RLA and RLB windows hold 1 to 32767 pixels in each direction", sink))
        return false;
    const std::size_t height = static_cast<std::size_t>(image.height);
    std::vector<std::string> errors(height);
    const std::vector<std::vector<std::uint8_t>> lines =
        encode_items(height, [&](std::size_t y, std::vector<std::uint8_t>& out) {
            thread_local Scratch scratch;
            return encode_scanline(image, static_cast<int>(y), keyword, scratch, out, errors[y]);
        });
    if (lines.empty()) {
        for (const std::string& e : errors)
            if (!e.empty()) {
                sink.fail(e);
                break;
            }
        return false;
    }
    std::size_t at = kHeaderSize + 4 * height;
    sink.put_bytes(header);
    for (const std::vector<std::uint8_t>& line : lines) {
        if (at + line.size() > INT32_MAX) {
            sink.fail(cat("cannot write the image as ", in_quotes(keyword),
                          ": it passes the 2 GiB its scanline offsets address"));
            return false;
        }
        sink.put_u32_be(static_cast<std::uint32_t>(at));
        at += line.size();
    }
    for (const std::vector<std::uint8_t>& line : lines)
        sink.put_bytes(line);
    return sink.ok();
}

/// The fields the two headers share, for an image of `image`'s size.
Header common_header(const fb::TypedImage& image) {
    Header h{};
    for (std::size_t at : {std::size_t{0}, std::size_t{8}}) {
        set_i16(h, at + 2, image.width - 1);
        set_i16(h, at + 6, image.height - 1);
    }
    set_i16(h, 16, 1);                                // frame
    set_i16(h, 20, 3);                                // colour channels
    set_i16(h, 22, image.components() == 4 ? 1 : 0);  // matte channels
    set_text(h, 400, "fbtrace");
    set_text(h, 580, "rgb");
    return h;
}

/// How one group of channels (colour or matte) is stored.
struct Channels {
    int count;
    int type;  // 0 byte, 1 word, 2 dword, 4 float
    int bits;
};

/// Decodes one channel record at `at` into `values` (width of them); advances `at`.
bool decode_record(const ByteReader& in, std::size_t& at, const Channels& ch, int scanline,
                   int channel, std::vector<std::uint32_t>& values, std::vector<float>& floats) {
    const std::size_t width = values.size();
    const auto where = [&] { return cat("scanline ", scanline, " channel ", channel); };
    if (!in.has(at, 2)) return in.truncated(at, 2, where() + "'s byte count");
    const std::size_t length = in.u16_be(at);
    at += 2;
    if (!in.has(at, length)) return in.truncated(at, length, where());
    const std::size_t end = at + length;
    if (ch.type == kFloatType) {
        if (length < width * 4)
            return in.fail(
                at, cat(where(), ": ", length, " bytes of raw floats for ", width, " pixels"));
        for (std::size_t x = 0; x < width; ++x)
            floats[x] = std::bit_cast<float>(in.u32_le(at + 4 * x));
        at = end;
        return true;
    }
    std::fill(values.begin(), values.end(), 0u);
    for (int plane = 0; plane < (ch.bits + 7) / 8; ++plane) {
        std::size_t x = 0;
        while (x < width) {
            if (at >= end)
                return in.fail(at, cat(where(), " ends after ", x, " of ", width,
                                       " pixels of byte plane ", plane));
            const int count = static_cast<std::int8_t>(in.u8(at++));
            const std::size_t n =
                count >= 0 ? static_cast<std::size_t>(count) + 1 : static_cast<std::size_t>(-count);
            if (n > width - x)
                return in.fail(at - 1, cat(where(), ": a packet of ", n, " bytes at x = ", x,
                                           " passes the scanline's width of ", width));
            const std::size_t data = count >= 0 ? 1 : n;
            if (data > end - at)
                return in.fail(at, cat(where(), ": a packet needs ", data,
                                       " bytes, its record has ", end - at, " left"));
            for (std::size_t i = 0; i < n; ++i, ++x)
                values[x] = values[x] << 8 | in.u8(count >= 0 ? at : at + i);
            at += data;
        }
    }
    at = end;
    return true;
}

/// Stores one decoded value of channel group `ch` as component `k` of the image's type: integers
/// rescaled to 8 or 16 bits or to 0..1 floats, floats kept or clamped and rounded to integers.
void store(fb::TypedImage& image, int x, int y, int k, const Channels& ch, std::uint32_t value,
           float f) {
    const bool out_float = image.component() == fb::ComponentType::kFloat;
    const int out_bits = image.component() == fb::ComponentType::kU16 ? 16 : 8;
    if (ch.type == kFloatType) {
        if (out_float) {
            image.set_float(x, y, k, f);
            return;
        }
        const float max = static_cast<float>((1u << out_bits) - 1u);
        const float v = f > 0.0f ? (f < 1.0f ? f : 1.0f) : 0.0f;
        image.set_uint(x, y, k, static_cast<std::uint32_t>(v * max + 0.5f));
        return;
    }
    if (out_float) {
        image.set_float(x, y, k,
                        static_cast<float>(value) / static_cast<float>((1u << ch.bits) - 1u));
        return;
    }
    image.set_uint(x, y, k, rescale_bits(value, ch.bits, out_bits));
}

/// The colour (first) or matte (second) channels of a header, checked.
std::optional<Channels> channels(const ByteReader& in, bool rla, bool matte) {
    const std::size_t count_at = matte ? 22 : 20;
    const std::size_t type_at = rla && matte ? 660 : 18;
    const std::size_t bits_at = matte ? 662 : 658;
    Channels ch{in.i16_be(count_at), in.i16_be(type_at), 8};
    if (rla && in.i16_be(bits_at) != 0) ch.bits = in.i16_be(bits_at);
    if (ch.count < 0) return in.fail(count_at, cat("negative channel count ", ch.count));
    if (ch.count == 0) return ch;
    if (ch.type == kFloatType) {
        ch.bits = 32;
        return ch;
    }
    if (ch.type < 0 || ch.type > 2)
        return in.fail(
            type_at, cat("unknown channel type ", ch.type, " (0 byte, 1 word, 2 dword, 4 float)"));
    // Real files say type 0 with 10 or 16 bits: the bit count decides.
    if (ch.bits < 1 || ch.bits > 16)
        return in.fail(bits_at,
                       cat("unsupported ", ch.bits, " bits per channel (1 to 16, or float)"));
    return ch;
}

// rgbe: its four bytes as 8-bit colour and matte.
bool write_rla(const fb::TypedImage& image, const WriteOptions&, ByteSink& sink) {
    Header h = common_header(image);
    const int bits = 8 * fb::component_bytes(image.component());
    const int storage = image.component() == fb::ComponentType::kFloat ? kFloatType : 0;
    const bool matte = image.components() == 4;
    set_i16(h, 18, storage);
    set_i16(h, 26, kRevision);
    set_i16(h, 658, bits);
    set_i16(h, 660, matte ? storage : 0);  // no matte channel: its type and bits are 0
    set_i16(h, 662, matte ? bits : 0);
    return write_family(image, h, "rla", sink);
}

bool write_rlb(const fb::TypedImage& image, const WriteOptions&, ByteSink& sink) {
    return write_family(image, common_header(image), "rlb", sink);
}

}  // namespace

std::optional<fb::TypedImage> read_rla(std::span<const std::uint8_t> bytes, const std::string& path,
                                       std::string& error) {
    const ByteReader in(bytes, path, error);
    if (!in.has(0, kHeaderSize)) return in.truncated(0, kHeaderSize, "the RLA header");
    const bool rla = in.u16_be(26) == kRevision;
    // Only the active window holds pixels; the full window is where it sits (not kept).
    const std::int64_t width = std::int64_t{in.i16_be(10)} - in.i16_be(8) + 1;
    const std::int64_t height = std::int64_t{in.i16_be(14)} - in.i16_be(12) + 1;
    const std::optional<Channels> colour = channels(in, rla, false);
    if (!colour) return std::nullopt;
    const std::optional<Channels> matte = channels(in, rla, true);
    if (!matte) return std::nullopt;
    if (colour->count != 1 && colour->count != 3)
        return in.fail(20, cat("unsupported ", colour->count, " colour channels (1 or 3)"));
    const bool alpha = matte->count > 0;
    const bool fp = colour->type == kFloatType;
    const bool wide = colour->bits > 8 || (alpha && matte->bits > 8 && matte->type != kFloatType);
    const DataTypeId type = fp     ? (alpha ? DataTypeId::kRgbaFp : DataTypeId::kRgbFp)
                            : wide ? (alpha ? DataTypeId::kRgba16 : DataTypeId::kRgb16)
                                   : (alpha ? DataTypeId::kRgba : DataTypeId::kRgb);
    if (!check_read_size(in, 8, width, height, type)) return std::nullopt;
    const std::size_t h = static_cast<std::size_t>(height);
    if (!in.has(kHeaderSize, 4 * h))
        return in.truncated(kHeaderSize, 4 * h, "the scanline offset table");
    // Every scanline starts inside the file before anything is allocated.
    for (std::size_t y = 0; y < h; ++y) {
        const std::size_t entry = kHeaderSize + 4 * y;
        if (in.u32_be(entry) >= in.size())
            return in.fail(entry, cat("scanline ", y, " starts at offset ", in.u32_be(entry),
                                      ", past the end of the file (", in.size(), " bytes)"));
    }
    fb::TypedImage image;
    image.allocate(type, static_cast<int>(width), static_cast<int>(height));
    std::vector<std::uint32_t> values(static_cast<std::size_t>(width));
    std::vector<float> floats(static_cast<std::size_t>(width));
    for (int y = 0; y < image.height; ++y) {
        std::size_t at = in.u32_be(kHeaderSize + 4 * static_cast<std::size_t>(y));
        for (int c = 0; c < colour->count + (alpha ? 1 : 0); ++c) {
            const Channels& ch = c < colour->count ? *colour : *matte;
            if (!decode_record(in, at, ch, y, c, values, floats)) return std::nullopt;
            const int first = c < colour->count ? (colour->count == 1 ? 0 : c) : 3;
            const int last = c < colour->count && colour->count == 1 ? 2 : first;
            for (int x = 0; x < image.width; ++x)
                for (int k = first; k <= last; ++k)
                    store(image, x, y, k, ch, values[static_cast<std::size_t>(x)],
                          floats[static_cast<std::size_t>(x)]);
        }
    }
    return image;
}

namespace {

/// The fields both headers share are sane: an active window, known channel counts.
bool sane_window(std::span<const std::uint8_t> head) {
    const auto i16 = [&](std::size_t at) {
        return static_cast<std::int16_t>(head[at] << 8 | head[at + 1]);
    };
    return i16(8) <= i16(10) && i16(12) <= i16(14) && i16(0) <= i16(2) && i16(4) <= i16(6) &&
           i16(20) >= 0 && i16(20) <= 16 && i16(22) >= 0 && i16(22) <= 16 && i16(24) >= 0;
}

}  // namespace

bool sniff_rla(std::span<const std::uint8_t> head) {
    return head.size() >= 28 && (head[26] << 8 | head[27]) == kRevision && sane_window(head);
}

bool sniff_rlb(std::span<const std::uint8_t> head) {
    // RLB has no magic number: ask for a whole header with the usual channel counts and text
    // fields (gamma, chromaticities) of printable characters or zeros.
    if (head.size() < kHeaderSize || (head[26] << 8 | head[27]) == kRevision) return false;
    if (!sane_window(head)) return false;
    const int storage = head[18] << 8 | head[19];
    const int colour = head[20] << 8 | head[21];
    const int matte = head[22] << 8 | head[23];
    if (storage > 2 || (colour != 1 && colour != 3) || matte > 1) return false;
    for (std::size_t at = 28; at < 140; ++at)
        if (head[at] != 0 && (head[at] < 32 || head[at] > 126)) return false;
    return true;
}

const FormatDesc& rla_format() {
    static const FormatDesc kRow = {
        .keyword = "rla",
        .extensions = {"rla"},
        .types = {DataTypeId::kRgba, DataTypeId::kRgba16, DataTypeId::kRgbaFp, DataTypeId::kRgb,
                  DataTypeId::kRgb16, DataTypeId::kRgbFp, DataTypeId::kRgbe},
        .compression = "RLE",
        .line_order = LineOrder::kBottomUp,
        .description = "8-bit, 16-bit or floating-point Utah/Wavefront color, type A",
        .max_dimension = kRlaMaxDimension,
        .encode = write_rla,
        .read = read_rla,
        .sniff = sniff_rla,
    };
    return kRow;
}

const FormatDesc& rlb_format() {
    static const FormatDesc kRow = {
        .keyword = "rlb",
        .extensions = {"rlb"},
        .types = {DataTypeId::kRgba, DataTypeId::kRgbe},
        .compression = "RLE",
        .line_order = LineOrder::kBottomUp,
        .description = "Utah/Wavefront color, type B",
        .max_dimension = kRlaMaxDimension,
        .encode = write_rlb,
        .read = read_rla,
        .sniff = sniff_rlb,
    };
    return kRow;
}

}  // namespace fbtrace::output
