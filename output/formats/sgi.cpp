// SGI image (`rgb`): run-length coded 8- and 16-bit RGB(A) (rgbe as its four bytes in 8-bit
// RGBA), and a reader of every SGI image of one to four channels.
//
// Format reference: Paul Haeberli, "The SGI Image File Format", version 1.00 (Silicon Graphics
// Computer Systems); layout facts in FORMATS.md "SGI image". All integers big-endian.
//
//   offset  size  field      value written
//   0       2     magic      474
//   2       1     storage    1 (run-length; 0 verbatim is read too)
//   3       1     bpc        1 (rgb, rgba) or 2 (rgb_16, rgba_16)
//   4       2     dimension  3 (1 and 2 are read too)
//   6       2     xsize      width
//   8       2     ysize      height
//   10      2     zsize      3 (rgb) or 4 (rgba)
//   12      4     pixmin     0
//   16      4     pixmax     255 or 65535
//   20      4     dummy      0
//   24      80    imagename  zero-filled
//   104     4     colormap   0 (normal)
//   108     404   dummy      0
//   512     ...   run-length: start table, ysize·zsize u32 file offsets, index
//                 row + channel·ysize; then the length table, same order; then the rows.
//                 verbatim: channel planes, each ysize rows of xsize values.
//
// Rows go bottom to top, channels planar. A run-length row is a sequence of count units (a
// byte for 8-bit, a u16 for 16-bit): low 7 bits n; high bit set: n values follow; clear: the
// next value repeats n times; a zero count ends every row (we always write it).
#include "output/formats/sgi.h"

#include <vector>

#include "output/formats/format_io.h"
#include "output/formats/rle.h"

namespace fbtrace::output {
namespace {

using fb::DataTypeId;

constexpr std::size_t kHeaderSize = 512;
constexpr std::uint16_t kMagic = 474;
constexpr std::size_t kMaxCount = 127;

/// Appends a count unit or a value of `bpc` bytes, big-endian.
void put_unit(std::vector<std::uint8_t>& out, std::uint32_t v, int bpc) {
    if (bpc == 2) out.push_back(static_cast<std::uint8_t>(v >> 8));
    out.push_back(static_cast<std::uint8_t>(v));
}

/// One row of one channel, run-length coded, appended to `out`.
template <typename T>
void encode_row(const std::vector<T>& row, int bpc, std::vector<RlePacket>& packets,
                std::vector<std::uint8_t>& out) {
    plan_rle_values(row.data(), row.size(), kMaxCount, kMaxCount, packets);
    for (const RlePacket& p : packets) {
        if (p.run) {
            put_unit(out, static_cast<std::uint32_t>(p.length), bpc);
            put_unit(out, row[p.start], bpc);
            continue;
        }
        put_unit(out, 0x80u | static_cast<std::uint32_t>(p.length), bpc);
        if (bpc == 1) {
            out.insert(out.end(), row.begin() + static_cast<std::ptrdiff_t>(p.start),
                       row.begin() + static_cast<std::ptrdiff_t>(p.start + p.length));
            continue;
        }
        for (std::size_t i = p.start; i < p.start + p.length; ++i)
            put_unit(out, row[i], bpc);
    }
    put_unit(out, 0, bpc);
}

/// Row `y` of channel `c` coded into `out`, its values gathered as `T` (bpc bytes).
template <typename T>
void encode_channel_row(const fb::TypedImage& image, int y, int c, int bpc,
                        std::vector<std::uint8_t>& out) {
    thread_local std::vector<T> row;
    thread_local std::vector<RlePacket> packets;
    row.resize(static_cast<std::size_t>(image.width));
    gather_channel(image, y, c, 0, row.size(), row.data());
    encode_row(row, bpc, packets, out);
}

std::string row_name(int row, int channel) {
    return cat("row ", row, " of channel ", channel);
}

/// Sets the file's channel `c` (of `zsize`) of pixel (x, y): grey goes to R, G and B.
void store(fb::TypedImage& image, int zsize, int x, int y, int c, std::uint32_t v) {
    if (zsize <= 2 && c == 0) {
        for (int k = 0; k < 3; ++k)
            image.set_uint(x, y, k, v);
        return;
    }
    image.set_uint(x, y, zsize == 2 ? 3 : c, v);
}

/// Decodes one run-length row from bytes [start, start + length) into row `y`, channel `c`.
bool decode_row(const ByteReader& in, std::size_t start, std::size_t length, int bpc, int zsize,
                int y, int c, fb::TypedImage& image) {
    const std::size_t end = start + length;
    const std::size_t width = static_cast<std::size_t>(image.width);
    const std::size_t unit = static_cast<std::size_t>(bpc);
    const auto value = [&](std::size_t at) {
        return bpc == 2 ? static_cast<std::uint32_t>(in.u16_be(at)) : in.u8(at);
    };
    std::size_t at = start;
    std::size_t x = 0;
    while (true) {
        if (at + unit > end) {
            // Some writers stop at the row's end without the zero count: accept a full row.
            if (x == width && at == end) return true;
            return in.fail(at, cat(row_name(y, c), " ends after ", x, " of ", width,
                                   " values, without a zero count"));
        }
        const std::uint32_t count = value(at);
        const std::size_t n = count & 0x7fu;
        if (n == 0) break;
        const bool literal = (count & 0x80u) != 0;
        if (n > width - x) {
            return in.fail(at, cat(row_name(y, c), ": a packet of ", n, " values at x = ", x,
                                   " passes the row's width of ", width));
        }
        at += unit;
        const std::size_t data = literal ? n * unit : unit;
        if (data > end - at) {
            return in.fail(at, cat(row_name(y, c), ": a packet needs ", data,
                                   " bytes, its row has ", end - at, " left"));
        }
        for (std::size_t i = 0; i < n; ++i, ++x)
            store(image, zsize, static_cast<int>(x), y, c, value(literal ? at + i * unit : at));
        at += data;
    }
    if (x != width) {
        return in.fail(at, cat(row_name(y, c), " holds ", x, " of ", width, " values"));
    }
    return true;
}

// rgbe: its four bytes as an 8-bit RGBA image (the seed's own example of RGBE transport).
bool write_sgi(const fb::TypedImage& image, const WriteOptions&, ByteSink& sink) {
    if (!check_write_size(image, "rgb", kSgiMaxDimension, kSgiMaxDimension,
                          "SGI images hold 1 to 65535 pixels in each direction", sink))
        return false;
    const int bpc = fb::component_bytes(image.component());
    const int zsize = image.components();
    const std::size_t rows =
        static_cast<std::size_t>(image.height) * static_cast<std::size_t>(zsize);
    const std::size_t data_start = kHeaderSize + rows * 8;
    // Table order: every row of channel 0, then channel 1, ...; each coded in parallel.
    const std::vector<std::vector<std::uint8_t>> coded =
        encode_items(rows, [&](std::size_t i, std::vector<std::uint8_t>& out) {
            const std::size_t h = static_cast<std::size_t>(image.height);
            const int y = static_cast<int>(i % h), c = static_cast<int>(i / h);
            if (bpc == 1)
                encode_channel_row<std::uint8_t>(image, y, c, bpc, out);
            else
                encode_channel_row<std::uint16_t>(image, y, c, bpc, out);
            return true;
        });
    std::vector<std::uint32_t> starts(rows), lengths(rows);
    std::size_t at = data_start;
    for (std::size_t i = 0; i < rows; ++i) {
        // The tables hold 32-bit offsets: the file must stay below 4 GiB.
        if (at + coded[i].size() > UINT32_MAX) {
            sink.fail(
                "cannot write the image as \"rgb\": the run-length data passes the 4 GiB "
                "an SGI offset table can address");
            return false;
        }
        starts[i] = static_cast<std::uint32_t>(at);
        lengths[i] = static_cast<std::uint32_t>(coded[i].size());
        at += coded[i].size();
    }
    sink.put_u16_be(kMagic);
    sink.put_u8(1);
    sink.put_u8(static_cast<std::uint8_t>(bpc));
    sink.put_u16_be(3);
    sink.put_u16_be(static_cast<std::uint16_t>(image.width));
    sink.put_u16_be(static_cast<std::uint16_t>(image.height));
    sink.put_u16_be(static_cast<std::uint16_t>(zsize));
    sink.put_u32_be(0);
    sink.put_u32_be(bpc == 2 ? 65535u : 255u);
    sink.put_zeros(kHeaderSize - 20);  // dummy, image name, colormap 0 (normal), dummy
    for (std::uint32_t s : starts)
        sink.put_u32_be(s);
    for (std::uint32_t l : lengths)
        sink.put_u32_be(l);
    for (const std::vector<std::uint8_t>& data : coded)
        sink.put_bytes(data);
    return sink.ok();
}

}  // namespace

std::optional<fb::TypedImage> read_sgi(std::span<const std::uint8_t> bytes, const std::string& path,
                                       std::string& error) {
    const ByteReader in(bytes, path, error);
    if (!in.has(0, kHeaderSize)) return in.truncated(0, kHeaderSize, "the SGI header");
    if (in.u16_be(0) != kMagic)
        return in.fail(0, cat("not an SGI image: magic ", in.u16_be(0), ", not 474"));
    const int storage = in.u8(2);
    const int bpc = in.u8(3);
    const int dimension = in.u16_be(4);
    if (storage > 1) return in.fail(2, cat("unknown storage ", storage, " (0 verbatim, 1 RLE)"));
    if (bpc != 1 && bpc != 2)
        return in.fail(3, cat("unsupported ", bpc, " bytes per channel (1 or 2)"));
    if (dimension < 1 || dimension > 3)
        return in.fail(4, cat("unsupported dimension ", dimension, " (1 to 3)"));
    const int width = in.u16_be(6);
    const int height = dimension == 1 ? 1 : in.u16_be(8);
    const int zsize = dimension < 3 ? 1 : in.u16_be(10);
    if (zsize < 1 || zsize > 4)
        return in.fail(10, cat("unsupported ", zsize, " channels (1 to 4)"));
    const std::uint32_t colormap = in.u32_be(104);
    if (colormap != 0)
        return in.fail(104, cat("colormap type ", colormap,
                                " (dithered, screen or colormap file) is not an image"));
    const bool alpha = zsize == 2 || zsize == 4;
    const DataTypeId type = bpc == 2 ? (alpha ? DataTypeId::kRgba16 : DataTypeId::kRgb16)
                                     : (alpha ? DataTypeId::kRgba : DataTypeId::kRgb);
    if (!check_read_size(in, 6, width, height, type)) return std::nullopt;
    const std::size_t w = static_cast<std::size_t>(width);
    const std::size_t h = static_cast<std::size_t>(height);
    const std::size_t rows = h * static_cast<std::size_t>(zsize);
    fb::TypedImage image;
    if (storage == 0) {
        const std::size_t need = rows * w * static_cast<std::size_t>(bpc);
        if (!in.has(kHeaderSize, need))
            return in.truncated(kHeaderSize, need, "the verbatim pixels");
        image.allocate(type, width, height);
        std::size_t at = kHeaderSize;
        for (int c = 0; c < zsize; ++c)
            for (int y = 0; y < height; ++y)
                for (int x = 0; x < width; ++x, at += static_cast<std::size_t>(bpc))
                    store(image, zsize, x, y, c,
                          bpc == 2 ? static_cast<std::uint32_t>(in.u16_be(at)) : in.u8(at));
        return image;
    }
    if (!in.has(kHeaderSize, rows * 8))
        return in.truncated(kHeaderSize, rows * 8, "the run-length offset and length tables");
    // Every row's data is in the file before anything is allocated.
    for (std::size_t i = 0; i < rows; ++i) {
        const std::size_t entry = kHeaderSize + i * 4;
        const std::size_t start = in.u32_be(entry);
        const std::size_t length = in.u32_be(entry + rows * 4);
        if (!in.has(start, length))
            return in.fail(entry, cat(row_name(static_cast<int>(i % h), static_cast<int>(i / h)),
                                      ": its data, bytes ", start, " to ", start + length,
                                      ", lies past the end of the file (", in.size(), " bytes)"));
    }
    image.allocate(type, width, height);
    for (int c = 0; c < zsize; ++c)
        for (int y = 0; y < height; ++y) {
            const std::size_t entry =
                kHeaderSize + 4 * (static_cast<std::size_t>(y) + static_cast<std::size_t>(c) * h);
            if (!decode_row(in, in.u32_be(entry), in.u32_be(entry + rows * 4), bpc, zsize, y, c,
                            image))
                return std::nullopt;
        }
    return image;
}

bool sniff_sgi(std::span<const std::uint8_t> head) {
    if (head.size() < 12) return false;
    const int dimension = head[4] << 8 | head[5];
    return (head[0] << 8 | head[1]) == kMagic && head[2] <= 1 && (head[3] == 1 || head[3] == 2) &&
           dimension >= 1 && dimension <= 3;
}

const FormatDesc& sgi_format() {
    static const FormatDesc kRow = {
        .keyword = "rgb",
        .extensions = {"rgb", "rgba", "sgi", "bw"},
        .types = {DataTypeId::kRgba, DataTypeId::kRgb, DataTypeId::kRgba16, DataTypeId::kRgb16,
                  DataTypeId::kRgbe},
        .compression = "RLE",
        .line_order = LineOrder::kBottomUp,
        .description = "Silicon Graphics 8-bit or 16-bit RGBA or RGB color",
        .max_dimension = kSgiMaxDimension,
        .encode = write_sgi,
        .read = read_sgi,
        .sniff = sniff_sgi,
    };
    return kRow;
}

}  // namespace fbtrace::output
