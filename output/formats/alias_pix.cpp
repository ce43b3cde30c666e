// Alias PIX (`alias`, 8-bit RGB) and a reader of 24- and 8-bit files.
//
// Format reference: Alias Research, "Alias PIX image format" (the `pix` header and run-length
// packets as read by Alias's tools and FFmpeg's `alias_pix` codec); layout facts in FORMATS.md
// "Alias PIX". Big-endian.
//
//   offset  size  field            value written
//   0       2     width
//   2       2     height
//   4       2     x offset         0 (unused)
//   6       2     y offset         0 (unused)
//   8       2     bits per pixel   24 (8 is read too: grey)
//   10      ...   packets from the top scanline down: count (1 to 255), then blue, green, red
//                 (24-bit) or one grey byte (8-bit); a packet never crosses a scanline
#include "output/formats/alias_pix.h"

#include <vector>

#include "output/formats/format_io.h"
#include "output/formats/rle.h"

namespace fbtrace::output {
namespace {

constexpr std::size_t kHeaderSize = 10;
constexpr std::size_t kMaxCount = 255;

bool write_alias_pix(const fb::TypedImage& image, const WriteOptions&, ByteSink& sink) {
    if (!check_write_size(image, "alias", kAliasMaxDimension, kAliasMaxDimension,
                          "Alias PIX images hold 1 to 65535 pixels in each direction", sink))
        return false;
    sink.put_u16_be(static_cast<std::uint16_t>(image.width));
    sink.put_u16_be(static_cast<std::uint16_t>(image.height));
    sink.put_u16_be(0);
    sink.put_u16_be(0);
    sink.put_u16_be(24);
    // Scanlines top to bottom, each coded in parallel into its own buffer; a pixel's three
    // components packed into one key make a run test one compare.
    const std::size_t w = static_cast<std::size_t>(image.width);
    const std::vector<std::vector<std::uint8_t>> lines = encode_items(
        static_cast<std::size_t>(image.height), [&](std::size_t i, std::vector<std::uint8_t>& out) {
            thread_local std::vector<std::uint32_t> keys, values;
            thread_local std::vector<RlePacket> packets;
            const int y = image.height - 1 - static_cast<int>(i);
            keys.assign(w, 0);
            values.resize(w);
            for (int c = 0; c < 3; ++c) {
                gather_channel(image, y, c, 0, w, values.data());
                for (std::size_t x = 0; x < w; ++x)
                    keys[x] |= (values[x] & 0xffu) << (8 * c);
            }
            plan_rle_values(keys.data(), w, kMaxCount, kMaxCount, packets);
            // Every packet is a run: a literal stretch is a packet of count 1 per pixel.
            for (const RlePacket& p : packets)
                for (std::size_t x = p.start; x < p.start + p.length; x += p.run ? p.length : 1) {
                    out.push_back(static_cast<std::uint8_t>(p.run ? p.length : 1));
                    for (int c = 2; c >= 0; --c)
                        out.push_back(static_cast<std::uint8_t>(keys[x] >> (8 * c)));
                }
            return true;
        });
    for (const std::vector<std::uint8_t>& line : lines)
        sink.put_bytes(line);
    return sink.ok();
}

}  // namespace

std::optional<fb::TypedImage> read_alias_pix(std::span<const std::uint8_t> bytes,
                                             const std::string& path, std::string& error) {
    const ByteReader in(bytes, path, error);
    if (!in.has(0, kHeaderSize)) return in.truncated(0, kHeaderSize, "the Alias PIX header");
    const int width = in.u16_be(0);
    const int height = in.u16_be(2);
    const int bits = in.u16_be(8);
    if (bits != 24 && bits != 8)
        return in.fail(8, cat("unsupported ", bits, " bits per pixel (24, or 8 for grey)"));
    if (!check_read_size(in, 0, width, height, fb::DataTypeId::kRgb)) return std::nullopt;
    const std::size_t packet = bits == 24 ? 4 : 2;
    const std::size_t w = static_cast<std::size_t>(width);
    // Runs of 255 at the most: the fewest bytes the scanlines can take, before allocating.
    const std::size_t least =
        (w + kMaxCount - 1) / kMaxCount * packet * static_cast<std::size_t>(height);
    if (!in.has(kHeaderSize, least))
        return in.truncated(kHeaderSize, least, cat(width, " x ", height, " pixels at the least"));
    fb::TypedImage image;
    image.allocate(fb::DataTypeId::kRgb, width, height);
    std::size_t at = kHeaderSize;
    for (int row = 0; row < height; ++row) {
        const int y = height - 1 - row;
        for (std::size_t x = 0; x < w;) {
            if (!in.has(at, packet)) return in.truncated(at, packet, cat("scanline ", row));
            const std::size_t count = in.u8(at);
            if (count == 0 || count > w - x)
                return in.fail(at, cat("scanline ", row, ": a run of ", count, " pixels at x = ", x,
                                       " does not fit its width of ", w));
            for (std::size_t i = 0; i < count; ++i, ++x)
                for (int c = 0; c < 3; ++c)
                    image.set_uint(
                        static_cast<int>(x), y, c,
                        in.u8(bits == 24 ? at + 3 - static_cast<std::size_t>(c) : at + 1));
            at += packet;
        }
    }
    return image;
}

bool sniff_alias_pix(std::span<const std::uint8_t> head) {
    if (head.size() < kHeaderSize + 1) return false;
    const int width = head[0] << 8 | head[1];
    const int height = head[2] << 8 | head[3];
    const int bits = head[8] << 8 | head[9];
    // No magic number: ask for a sane header and a first run that fits the first scanline.
    return width > 0 && height > 0 && (bits == 24 || bits == 8) && head[10] > 0 &&
           head[10] <= width;
}

const FormatDesc& alias_pix_format() {
    static const FormatDesc kRow = {
        .keyword = "alias",
        .extensions = {"pix", "als"},
        .types = {fb::DataTypeId::kRgb},
        .compression = "RLE",
        .line_order = LineOrder::kTopDown,
        .description = "Alias color",
        .max_dimension = kAliasMaxDimension,
        .encode = write_alias_pix,
        .read = read_alias_pix,
        .sniff = sniff_alias_pix,
    };
    return kRow;
}

}  // namespace fbtrace::output
