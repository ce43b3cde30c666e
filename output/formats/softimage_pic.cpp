// Softimage PICTURE (`pic`, 8-bit and 16-bit RGBA; rgbe as its four bytes in 8-bit RGBA) and
// Softimage depth (`Zpic`), and readers of both.
//
// Format reference: Softimage, "Softimage 3D Picture File Format" (Softimage wiki, "INFO: PIC
// file format"); Zpic: Softimage documentation and our no-hit value (SPEC.md §5); layout facts
// in FORMATS.md "Softimage PICTURE and depth". Big-endian.
//
//   offset  size  field         value written
//   0       4     magic         0x5380F634
//   4       4     version       3.71 (float)
//   8       80    comment       zero-filled
//   88      4     id            "PICT"
//   92      2     width
//   94      2     height
//   96      4     pixel ratio   1.0 (float)
//   100     2     fields        3 (full frame)
//   102     2     pad           0
//   104     4·n   channel packets: chained (1 if another follows), bits (8 or 16), type (0
//                 uncompressed, 1 pure run-length, 2 mixed run-length), channel mask (R 0x80,
//                 G 0x40, B 0x20, A 0x10); written: {1, b, 2, RGB} and {0, b, 2, A}, b = 8
//                 (rgba) or 16 (rgba_16)
//   ...           pixels, scanlines top to bottom; in each scanline every packet's channels in
//                 turn, a pixel being the packet's channels in R, G, B, A order, each 1 byte
//                 (8-bit packets) or a big-endian u16 (16-bit packets)
//
// 16-bit packets are rare (the seed's table has 8-bit `pic` only; rgba_16 is ours): a file may
// mix depths per packet (samples: mixed-bitdepth.pic, a 16-bit R and an 8-bit G packet). Such
// a file reads as 16-bit, 8-bit values widened by v · 257, which keeps them exactly.
//
// Mixed run-length: a count byte n; n < 128: n + 1 pixels follow; n = 128: a u16 count and one
// pixel repeated that often; n > 128: one pixel repeated n − 127 times. Pure run-length: a count
// byte (1 to 255) and one pixel. Runs stay inside a scanline.
//
// Zpic: no header; one big-endian float per pixel in the .pic's scanline order (top to bottom):
// −depth (negative camera-space Z), −100000 where nothing was hit.
#include "output/formats/softimage_pic.h"

#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include "output/formats/format_io.h"
#include "output/formats/rle.h"

namespace fbtrace::output {
namespace {

using fb::DataTypeId;

constexpr std::size_t kHeaderSize = 104;
constexpr std::uint32_t kMagic = 0x5380f634;
constexpr float kVersion = 3.71f;
constexpr std::size_t kMaxPackets = 8;
constexpr std::size_t kMaxLiteral = 128;
constexpr std::size_t kMaxRun = 65535;

enum PacketType : std::uint8_t { kUncompressed = 0, kPureRle = 1, kMixedRle = 2 };

/// One channel packet: which of R, G, B, A (components 0 to 3) it holds and how.
struct Packet {
    int type;
    int bytes;  // per channel value: 1 (8 bits) or 2 (16 bits)
    std::vector<int> components;
};

/// Appends one scanline of `count` components from `first` of row `y`, mixed run-length
/// coded. Each pixel's components are packed into one key, so a run test is one compare.
void encode_scanline(const fb::TypedImage& image, int y, int first, int count,
                     std::vector<std::uint64_t>& keys, std::vector<RlePacket>& packets,
                     std::vector<std::uint8_t>& out) {
    const bool wide = image.component() == fb::ComponentType::kU16;
    const std::size_t w = static_cast<std::size_t>(image.width);
    keys.assign(w, 0);
    std::vector<std::uint32_t> values(w);
    for (int c = first; c < first + count; ++c) {
        gather_channel(image, y, c, 0, w, values.data());
        for (std::size_t x = 0; x < w; ++x)
            keys[x] = keys[x] << 16 | values[x];
    }
    const auto pixel = [&](std::size_t x) {
        for (int k = count - 1; k >= 0; --k) {
            const auto v = static_cast<std::uint16_t>(keys[x] >> (16 * k));
            if (wide) out.push_back(static_cast<std::uint8_t>(v >> 8));
            out.push_back(static_cast<std::uint8_t>(v));
        }
    };
    plan_rle_values(keys.data(), w, kMaxRun, kMaxLiteral, packets);
    for (const RlePacket& p : packets) {
        if (!p.run) {
            out.push_back(static_cast<std::uint8_t>(p.length - 1));
            for (std::size_t x = p.start; x < p.start + p.length; ++x)
                pixel(x);
        } else if (p.length <= 128) {
            out.push_back(static_cast<std::uint8_t>(p.length + 127));
            pixel(p.start);
        } else {
            out.push_back(128);
            out.push_back(static_cast<std::uint8_t>(p.length >> 8));
            out.push_back(static_cast<std::uint8_t>(p.length));
            pixel(p.start);
        }
    }
}

/// The packet table at offset 104; `at` ends where the pixels start.
std::optional<std::vector<Packet>> read_packets(const ByteReader& in, std::size_t& at) {
    std::vector<Packet> packets;
    bool chained = true;
    while (chained) {
        if (packets.size() == kMaxPackets)
            return in.fail(at, cat("more than ", kMaxPackets, " channel packets"));
        if (!in.has(at, 4)) return in.truncated(at, 4, "a channel packet");
        chained = in.u8(at) != 0;
        const int bits = in.u8(at + 1);
        const int type = in.u8(at + 2);
        const int mask = in.u8(at + 3);
        if (bits != 8 && bits != 16)
            return in.fail(at + 1, cat("unsupported ", bits, "-bit channels (8 or 16)"));
        if (type > kMixedRle)
            return in.fail(at + 2, cat("unknown packet type ", type,
                                       " (0 uncompressed, 1 pure RLE, 2 mixed RLE)"));
        if (mask == 0 || (mask & 0x0f) != 0)
            return in.fail(at + 3, cat("channel mask ", mask, " names no channel or unknown ones"));
        Packet p{type, bits / 8, {}};
        for (int c = 0; c < 4; ++c)
            if (mask & (0x80 >> c)) p.components.push_back(c);
        packets.push_back(std::move(p));
        at += 4;
    }
    return packets;
}

/// Decodes one scanline of one packet at `at` into row `y`; advances `at`.
bool decode_scanline(const ByteReader& in, std::size_t& at, const Packet& p, int scanline, int y,
                     bool rgb_only, fb::TypedImage& image) {
    const std::size_t width = static_cast<std::size_t>(image.width);
    const std::size_t size = p.components.size() * static_cast<std::size_t>(p.bytes);
    // An 8-bit packet in a 16-bit image widens by v · 257 (0xff → 0xffff).
    const std::uint32_t widen =
        image.component() == fb::ComponentType::kU16 && p.bytes == 1 ? 257 : 1;
    const auto store = [&](std::size_t x, std::size_t from) {
        for (std::size_t k = 0; k < p.components.size(); ++k) {
            const int c = p.components[k];
            if (rgb_only && c == 3) continue;
            const std::uint32_t v =
                p.bytes == 2 ? in.u16_be(from + 2 * k) : in.u8(from + k) * widen;
            image.set_uint(static_cast<int>(x), y, c, v);
        }
    };
    std::size_t x = 0;
    while (x < width) {
        std::size_t n = width - x;
        bool run = false;
        if (p.type != kUncompressed) {
            if (!in.has(at, 1)) return in.truncated(at, 1, cat("scanline ", scanline));
            const std::size_t count = in.u8(at++);
            if (p.type == kPureRle) {
                n = count;
                run = true;
            } else if (count < 128) {
                n = count + 1;
            } else if (count == 128) {
                if (!in.has(at, 2)) return in.truncated(at, 2, cat("scanline ", scanline));
                n = in.u16_be(at);
                at += 2;
                run = true;
            } else {
                n = count - 127;
                run = true;
            }
            if (n == 0 || n > width - x)
                return in.fail(at - 1,
                               cat("scanline ", scanline, ": a packet of ", n, " pixels at x = ", x,
                                   " does not fit its width of ", width));
        }
        const std::size_t data = run ? size : n * size;
        if (!in.has(at, data)) return in.truncated(at, data, cat("scanline ", scanline));
        for (std::size_t i = 0; i < n; ++i, ++x)
            store(x, run ? at : at + i * size);
        at += data;
    }
    return true;
}

/// The width and height in a Softimage PICTURE header, read from the file at `pic`.
bool companion_size(const std::filesystem::path& pic, int& width, int& height, std::string& why) {
    std::FILE* f = std::fopen(pic.c_str(), "rb");
    if (!f) {
        why = std::strerror(errno);
        return false;
    }
    std::uint8_t h[kHeaderSize];
    const std::size_t n = std::fread(h, 1, kHeaderSize, f);
    std::fclose(f);
    if (n != kHeaderSize || !sniff_pic(std::span<const std::uint8_t>(h, n))) {
        why = "it is not a Softimage picture";
        return false;
    }
    width = h[92] << 8 | h[93];
    height = h[94] << 8 | h[95];
    return true;
}

bool write_pic(const fb::TypedImage& image, const WriteOptions&, ByteSink& sink) {
    // rgbe: its four bytes as 8-bit RGB and alpha.
    const bool alpha = image.components() == 4;
    const bool wide = fb::component_bytes(image.component()) == 2;
    if (!check_write_size(image, "pic", kPicMaxDimension, kPicMaxDimension,
                          "Softimage pictures hold 1 to 65535 pixels in each direction", sink))
        return false;
    sink.put_u32_be(kMagic);
    sink.put_f32_be(kVersion);
    sink.put_zeros(80);
    sink.put_bytes("PICT", 4);
    sink.put_u16_be(static_cast<std::uint16_t>(image.width));
    sink.put_u16_be(static_cast<std::uint16_t>(image.height));
    sink.put_f32_be(1.0f);
    sink.put_u16_be(3);
    sink.put_u16_be(0);
    // Packets: chained flag, bits, type, channel mask (0x80 R, 0x40 G, 0x20 B, 0x10 A); an
    // image without alpha has only the RGB packet, unchained.
    const std::uint8_t bits = wide ? 16 : 8;
    const std::uint8_t chained = alpha ? 1 : 0;
    const std::uint8_t packets[8] = {chained, bits, kMixedRle, 0xe0, 0, bits, kMixedRle, 0x10};
    sink.put_bytes(packets, alpha ? 8 : 4);
    // Scanlines top to bottom, each coded in parallel into its own buffer.
    const std::size_t height = static_cast<std::size_t>(image.height);
    const std::vector<std::vector<std::uint8_t>> lines =
        encode_items(height, [&](std::size_t i, std::vector<std::uint8_t>& out) {
            thread_local std::vector<std::uint64_t> keys;
            thread_local std::vector<RlePacket> plan;
            const int y = image.height - 1 - static_cast<int>(i);
            encode_scanline(image, y, 0, 3, keys, plan, out);
            if (alpha) encode_scanline(image, y, 3, 1, keys, plan, out);
            return true;
        });
    for (const std::vector<std::uint8_t>& line : lines)
        sink.put_bytes(line);
    return sink.ok();
}

bool write_zpic(const fb::TypedImage& image, const WriteOptions&, ByteSink& sink) {
    if (!check_write_size(image, "Zpic", kPicMaxDimension, kPicMaxDimension,
                          "a Zpic matches a Softimage picture of 1 to 65535 pixels in each "
                          "direction",
                          sink))
        return false;
    const std::size_t w = static_cast<std::size_t>(image.width);
    std::vector<std::uint32_t> depths(w);
    for (int y = image.height - 1; y >= 0 && sink.ok(); --y) {
        gather_channel(image, y, 0, 0, w, depths.data());
        std::uint8_t* out = sink.extend(4 * w);
        for (std::size_t x = 0; x < w; ++x) {
            const float depth = std::bit_cast<float>(depths[x]);
            const float v = depth == 0.0f ? kZpicNoHit : -depth;
            const auto bits = std::bit_cast<std::uint32_t>(v);
            for (int b = 0; b < 4; ++b)
                out[4 * x + static_cast<std::size_t>(b)] =
                    static_cast<std::uint8_t>(bits >> (24 - 8 * b));
        }
    }
    return sink.ok();
}

}  // namespace

std::optional<fb::TypedImage> read_pic(std::span<const std::uint8_t> bytes, const std::string& path,
                                       std::string& error) {
    const ByteReader in(bytes, path, error);
    if (!in.has(0, kHeaderSize)) return in.truncated(0, kHeaderSize, "the Softimage header");
    if (in.u32_be(0) != kMagic) return in.fail(0, "not a Softimage picture: wrong magic number");
    if (std::memcmp(bytes.data() + 88, "PICT", 4) != 0)
        return in.fail(88, "not a Softimage picture: \"PICT\" missing");
    const int width = in.u16_be(92);
    const int height = in.u16_be(94);
    std::size_t at = kHeaderSize;
    const std::optional<std::vector<Packet>> packets = read_packets(in, at);
    if (!packets) return std::nullopt;
    bool alpha = false, wide = false;
    for (const Packet& p : *packets) {
        wide = wide || p.bytes == 2;
        for (int c : p.components)
            alpha = alpha || c == 3;
    }
    const DataTypeId type = wide ? (alpha ? DataTypeId::kRgba16 : DataTypeId::kRgb16)
                                 : (alpha ? DataTypeId::kRgba : DataTypeId::kRgb);
    if (!check_read_size(in, 92, width, height, type)) return std::nullopt;
    // At least the bytes the scanlines take with the longest runs (a count byte and a pixel
    // each; uncompressed: every pixel) are in the file before anything is allocated.
    const std::size_t w = static_cast<std::size_t>(width);
    std::size_t least = 0;
    for (const Packet& p : *packets) {
        const std::size_t n = p.components.size() * static_cast<std::size_t>(p.bytes);
        least += p.type == kUncompressed ? w * n
                 : p.type == kPureRle    ? (w + 254) / 255 * (1 + n)
                                         : (w + kMaxRun - 1) / kMaxRun * (1 + n);
    }
    least *= static_cast<std::size_t>(height);
    if (!in.has(at, least))
        return in.truncated(at, least, cat(width, " x ", height, " pixels at the least"));
    fb::TypedImage image;
    image.allocate(type, width, height);
    for (int row = 0; row < height; ++row)
        for (const Packet& p : *packets)
            if (!decode_scanline(in, at, p, row, height - 1 - row, !alpha, image))
                return std::nullopt;
    return image;
}

bool sniff_pic(std::span<const std::uint8_t> head) {
    return head.size() >= 92 && head[0] == 0x53 && head[1] == 0x80 && head[2] == 0xf6 &&
           head[3] == 0x34 && std::memcmp(head.data() + 88, "PICT", 4) == 0;
}

std::optional<fb::TypedImage> read_zpic(std::span<const std::uint8_t> bytes,
                                        const std::string& path, std::string& error) {
    const ByteReader in(bytes, path, error);
    const std::filesystem::path pic = std::filesystem::path(path).replace_extension(".pic");
    int width = 0, height = 0;
    std::string why;
    if (pic == std::filesystem::path(path) || !companion_size(pic, width, height, why))
        return in.fail(0, cat("a Zpic has no header: its size comes from the Softimage picture "
                              "of the same name, ",
                              pic.string(), ", which cannot be read (",
                              why.empty() ? "it is this file" : why, ")"));
    if (!check_read_size(in, 0, width, height, DataTypeId::kZ)) return std::nullopt;
    const std::size_t need = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4;
    if (bytes.size() != need)
        return in.fail(std::min(need, bytes.size()),
                       cat("a Zpic of ", width, " x ", height, " pixels (the size of ",
                           pic.string(), ") has ", need, " bytes, this file has ", bytes.size()));
    fb::TypedImage image;
    image.allocate(DataTypeId::kZ, width, height);
    std::size_t at = 0;
    for (int y = height - 1; y >= 0; --y)
        for (int x = 0; x < width; ++x, at += 4) {
            const float v = in.f32_be(at);
            image.set_float(x, y, 0, v == kZpicNoHit ? 0.0f : -v);
        }
    return image;
}

bool sniff_zpic(std::span<const std::uint8_t>) {
    return false;
}

const FormatDesc& pic_format() {
    static const FormatDesc kRow = {
        .keyword = "pic",
        .extensions = {"pic"},
        .types = {DataTypeId::kRgba, DataTypeId::kRgba16, DataTypeId::kRgb, DataTypeId::kRgb16,
                  DataTypeId::kRgbe},
        .compression = "RLE",
        .line_order = LineOrder::kTopDown,
        .description = "8-bit or 16-bit Softimage color",
        .max_dimension = kPicMaxDimension,
        .encode = write_pic,
        .read = read_pic,
        .sniff = sniff_pic,
    };
    return kRow;
}

// Headerless: read with the size of the .pic of the same name beside it.
const FormatDesc& zpic_format() {
    static const FormatDesc kRow = {
        .keyword = "Zpic",
        .extensions = {"zpic"},
        .types = {DataTypeId::kZ},
        .compression = "--",
        .line_order = LineOrder::kTopDown,
        .description = "Softimage depth map (read with the .pic beside it)",
        .max_dimension = kPicMaxDimension,
        .encode = write_zpic,
        .read = read_zpic,
        .sniff = sniff_zpic,
        .sidecar = "pic",
    };
    return kRow;
}

}  // namespace fbtrace::output
