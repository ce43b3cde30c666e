// The Windows BMP writer (`bmp`). The seed lists bmp as run-length coded, but BMP codes runs
// only for palette images (BI_RLE8, BI_RLE4): an image of at most 256 distinct colours is
// written as BI_RLE8 with its palette (lossless), any other as uncompressed 24-bit BI_RGB.
//
// Format reference: Microsoft, "Bitmap Storage" / BITMAPINFOHEADER and "Bitmap Compression"
// (BI_RLE8 encoded and absolute modes, escapes 0 0 end of line, 0 1 end of bitmap);
// FORMATS.md "BMP". All fields little-endian.
//
//   offset  size  field                 value
//   0       2     signature             "BM"
//   2       4     file size             bytes in the file
//   6       4     reserved              0
//   10      4     pixel data offset     54 (+ 4 · palette entries)
//   14      4     header size           40 (BITMAPINFOHEADER)
//   18      4     width                 signed, > 0
//   22      4     height                signed, > 0: rows bottom to top (as we store them)
//   26      2     planes                1
//   28      2     bits per pixel        8 (RLE8) or 24
//   30      4     compression           1 BI_RLE8 or 0 BI_RGB
//   34      4     image size            bytes of pixel data
//   38      8     pixels per metre x, y 2835, 2835 (72 dpi; a `dpi` option's value)
//   46      4     colours used          palette entries (RLE8), 0 (24-bit)
//   50      4     important colours     0
//   54      4·n   palette               B, G, R, 0; sorted by colour (B, G, R packed as R<<16..)
//   then          pixels                RLE8: per row runs (count 1..255, index) and absolute
//                                       stretches (0, n 3..255, n indices, a pad byte if n is
//                                       odd); each row ends 0 0, the last one 0 1 alone.
//                                       24-bit: B, G, R per pixel, rows padded to 4 bytes.
#include "output/formats/bmp.h"

#include "output/formats/oiio_formats.h"
#include "output/formats/rle.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <vector>

namespace fbtrace::output {
namespace {

constexpr std::uint32_t kHeadersSize = 54;
constexpr std::uint32_t kPixelsPerMetre = 2835;
constexpr std::size_t kMaxPalette = 256;
constexpr int kMaxRun = 255;
constexpr std::size_t kInfoHeaderAt = 14;
constexpr std::uint32_t kCoreHeaderSize = 12;  // OS/2 BITMAPCOREHEADER: unsigned height

/// The compression field's values (BITMAPINFOHEADER biCompression).
constexpr std::array<std::string_view, 7> kCompressions = {
    "--", "RLE8", "RLE4", "bitfields", "JPEG", "PNG", "alpha bitfields"};

std::uint32_t u32_le(std::span<const std::uint8_t> b, std::size_t at) {
    return static_cast<std::uint32_t>(b[at]) | static_cast<std::uint32_t>(b[at + 1]) << 8 |
           static_cast<std::uint32_t>(b[at + 2]) << 16 |
           static_cast<std::uint32_t>(b[at + 3]) << 24;
}

std::uint32_t packed(const std::uint8_t* rgb) {
    return static_cast<std::uint32_t>(rgb[0]) << 16 | static_cast<std::uint32_t>(rgb[1]) << 8 |
           rgb[2];
}

/// A tiny open-addressing set of at most 256 colours (a table of 1024 slots).
class Palette {
  public:
    /// Adds `c`; false if that would make more than 256 colours.
    bool add(std::uint32_t c) {
        std::size_t i = slot(c);
        if (used_[i]) return true;
        if (colours_.size() == kMaxPalette) return false;
        used_[i] = true;
        keys_[i] = c;
        colours_.push_back(c);
        return true;
    }
    /// Sorts the colours and numbers them in that order.
    void sort() {
        std::sort(colours_.begin(), colours_.end());
        for (std::size_t k = 0; k < colours_.size(); ++k)
            index_[slot(colours_[k])] = static_cast<std::uint8_t>(k);
    }
    std::uint8_t index(std::uint32_t c) const { return index_[slot(c)]; }
    const std::vector<std::uint32_t>& colours() const { return colours_; }

  private:
    static constexpr std::size_t kSlots = 1024;
    std::size_t slot(std::uint32_t c) const {
        std::size_t i = (c * 2654435761u) >> 22;  // the top 10 bits of a Fibonacci hash
        while (used_[i] && keys_[i] != c)
            i = (i + 1) % kSlots;
        return i;
    }
    std::array<bool, kSlots> used_{};
    std::array<std::uint32_t, kSlots> keys_{};
    std::array<std::uint8_t, kSlots> index_{};
    std::vector<std::uint32_t> colours_;
};

/// One row of indices as BI_RLE8 runs and absolute stretches, then its end-of-line escape
/// (`last`: the end-of-bitmap escape instead).
void encode_rle8_row(const std::vector<std::uint8_t>& row, bool last,
                     std::vector<std::uint8_t>& out) {
    const int w = static_cast<int>(row.size());
    int i = 0;
    while (i < w) {
        int run = 1;
        while (i + run < w && run < kMaxRun && row[i + run] == row[i])
            ++run;
        if (run >= 2) {
            out.push_back(static_cast<std::uint8_t>(run));
            out.push_back(row[i]);
            i += run;
            continue;
        }
        // A stretch of pixels that do not repeat, up to the next run of two.
        int j = i;
        while (j < w && j - i < kMaxRun && !(j + 1 < w && row[j] == row[j + 1]))
            ++j;
        const int n = j - i;
        if (n >= 3) {
            out.push_back(0);
            out.push_back(static_cast<std::uint8_t>(n));
            out.insert(out.end(), row.begin() + i, row.begin() + j);
            if (n % 2) out.push_back(0);  // absolute stretches end on a 16-bit boundary
        } else {
            for (int k = i; k < j; ++k) {
                out.push_back(1);
                out.push_back(row[k]);
            }
        }
        i = j;
    }
    out.push_back(0);
    out.push_back(last ? 1 : 0);
}

/// Pixels per metre of a `dpi` statement option (72 dpi without one); 0.0254 m to the inch.
std::uint32_t pixels_per_metre(const WriteOptions& o) {
    if (!o.dpi) return kPixelsPerMetre;
    return static_cast<std::uint32_t>(std::clamp(std::lround(*o.dpi / 0.0254), 1L, 0x7fffffffL));
}

void put_headers(ByteSink& sink, const fb::TypedImage& image, std::uint16_t bits,
                 std::uint32_t compression, std::uint32_t palette, std::uint32_t pixel_bytes,
                 std::uint32_t ppm) {
    const std::uint32_t offset = kHeadersSize + 4 * palette;
    sink.put_u8('B');
    sink.put_u8('M');
    sink.put_u32_le(offset + pixel_bytes);
    sink.put_u32_le(0);
    sink.put_u32_le(offset);
    sink.put_u32_le(40);
    sink.put_u32_le(static_cast<std::uint32_t>(image.width));
    sink.put_u32_le(static_cast<std::uint32_t>(image.height));
    sink.put_u16_le(1);
    sink.put_u16_le(bits);
    sink.put_u32_le(compression);
    sink.put_u32_le(pixel_bytes);
    sink.put_u32_le(ppm);
    sink.put_u32_le(ppm);
    sink.put_u32_le(palette);
    sink.put_u32_le(0);
}

bool write_rle8(const fb::TypedImage& image, Palette& palette, std::uint32_t ppm, ByteSink& sink) {
    palette.sort();
    // Rows are coded in parallel, each into its own buffer, then concatenated.
    const std::size_t w = static_cast<std::size_t>(image.width);
    const std::vector<std::vector<std::uint8_t>> rows = encode_items(
        static_cast<std::size_t>(image.height), [&](std::size_t y, std::vector<std::uint8_t>& out) {
            thread_local std::vector<std::uint8_t> row;
            row.resize(w);
            const std::uint8_t* in = image.bytes.data() + y * w * 3;
            std::uint32_t last_colour = packed(in);
            std::uint8_t last_index = palette.index(last_colour);
            for (std::size_t x = 0; x < w; ++x) {
                const std::uint32_t c = packed(in + 3 * x);
                if (c != last_colour) {
                    last_colour = c;
                    last_index = palette.index(c);
                }
                row[x] = last_index;
            }
            encode_rle8_row(row, y + 1 == static_cast<std::size_t>(image.height), out);
            return true;
        });
    std::size_t data_size = 0;
    for (const std::vector<std::uint8_t>& r : rows)
        data_size += r.size();
    const auto entries = static_cast<std::uint32_t>(palette.colours().size());
    put_headers(sink, image, 8, 1, entries, static_cast<std::uint32_t>(data_size), ppm);
    for (std::uint32_t c : palette.colours()) {
        sink.put_u8(static_cast<std::uint8_t>(c));
        sink.put_u8(static_cast<std::uint8_t>(c >> 8));
        sink.put_u8(static_cast<std::uint8_t>(c >> 16));
        sink.put_u8(0);
    }
    for (const std::vector<std::uint8_t>& r : rows)
        sink.put_bytes(r);
    return sink.ok();
}

bool write_rgb24(const fb::TypedImage& image, std::uint32_t ppm, ByteSink& sink) {
    const std::size_t row_bytes = (static_cast<std::size_t>(image.width) * 3 + 3) / 4 * 4;
    put_headers(sink, image, 24, 0, 0, static_cast<std::uint32_t>(row_bytes * image.height), ppm);
    std::vector<std::uint8_t> row(row_bytes, 0);
    for (int y = 0; y < image.height && sink.ok(); ++y) {
        const std::uint8_t* in = image.bytes.data() + static_cast<std::size_t>(y) * image.width * 3;
        for (std::size_t i = 0; i < static_cast<std::size_t>(image.width) * 3; i += 3) {
            row[i] = in[i + 2];
            row[i + 1] = in[i + 1];
            row[i + 2] = in[i];
        }
        sink.put_bytes(row);
    }
    return sink.ok();
}

}  // namespace

bool bmp_fits(int width, int height, fb::DataTypeId, std::string& why) {
    const std::uint64_t row = (static_cast<std::uint64_t>(width) * 3 + 3) / 4 * 4;
    if (kHeadersSize + row * static_cast<std::uint64_t>(height) <= 0xffffffffu) return true;
    why = "\"bmp\" cannot hold a " + std::to_string(width);
    why += 'x';
    why += std::to_string(height);
    why += " image: its 32-bit file-size field limits a 24-bit file to 4 GiB";
    return false;
}

std::optional<FileLayout> bmp_layout(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < kInfoHeaderAt + 4 || bytes[0] != 'B' || bytes[1] != 'M') return std::nullopt;
    const std::uint32_t header = u32_le(bytes, kInfoHeaderAt);
    if (header == kCoreHeaderSize) return FileLayout{LineOrder::kBottomUp, "--"};
    if (header < 40 || bytes.size() < 34) return std::nullopt;
    // A negative height means the rows go top to bottom.
    const auto height = static_cast<std::int32_t>(u32_le(bytes, 22));
    const std::uint32_t compression = u32_le(bytes, 30);
    if (compression >= kCompressions.size()) return std::nullopt;
    return FileLayout{height < 0 ? LineOrder::kTopDown : LineOrder::kBottomUp,
                      std::string(kCompressions[compression])};
}

namespace {

bool write_bmp(const fb::TypedImage& image, const WriteOptions& options, ByteSink& sink) {
    if (image.width < 1 || image.height < 1) {
        sink.fail("cannot write an empty image as \"bmp\"");
        return false;
    }
    std::string why;
    if (!bmp_fits(image.width, image.height, image.type, why)) {
        sink.fail(why);
        return false;
    }
    Palette palette;
    const std::size_t pixels = static_cast<std::size_t>(image.width) * image.height;
    bool few = true;
    std::uint32_t previous = 0x1000000;  // no colour: the first pixel is always added
    for (std::size_t i = 0; i < pixels && few; ++i) {
        // A repeat of the previous pixel's colour is in the palette already.
        const std::uint32_t c = packed(&image.bytes[3 * i]);
        if (c != previous) few = palette.add(c);
        previous = c;
    }
    const std::uint32_t ppm = pixels_per_metre(options);
    return few ? write_rle8(image, palette, ppm, sink) : write_rgb24(image, ppm, sink);
}

}  // namespace

const FormatDesc& bmp_format() {
    static const FormatDesc kRow = {
        .keyword = "bmp",
        .extensions = {"bmp"},
        .types = {fb::DataTypeId::kRgb},
        .compression = "RLE",
        .line_order = LineOrder::kBottomUp,
        .description = "MS Windows color: RLE8 and a palette if <= 256 colors, else 24-bit",
        .max_dimension = INT_MAX,
        .encode = write_bmp,
        .read = read_oiio_image<OiioFormat::kBmp>,
        .sniff = sniff_oiio_image<OiioFormat::kBmp>,
        .fits = bmp_fits,
        .layout = bmp_layout,
        .takes_dpi = true,
        .library_reads = true,
    };
    return kRow;
}

}  // namespace fbtrace::output
