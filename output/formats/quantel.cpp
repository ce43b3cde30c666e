// Abekas / Quantel YUV frames (`qntpal` 720 x 576, `qntntsc` 720 x 486, rgb), and a reader.
//
// Format reference: ITU-R BT.601 (4:2:2 studio-range Y'CbCr, 720 active samples a line) as
// stored by Abekas A60 and Quantel machines: the raw frame of netpbm's `yuvtoppm` and FFmpeg's
// `uyvy422`; layout facts in FORMATS.md "Abekas / Quantel".
//
//   offset       size     field
//   0            2·720·H  one frame, no header: rows top to bottom, each 360 pixel pairs
//                         Cb, Y0, Cr, Y1 (UYVY), one byte each
//
// Y = 16 + 219·(0.299 R + 0.587 G + 0.114 B), Cb and Cr = 128 + 224·(scaled B − Y, R − Y), from
// 0..1 RGB. The chroma of a pair is sited on its left pixel and filtered [1 2 1] / 4 across
// that pixel and its neighbours (edges repeat). The reader interpolates the chroma of odd
// pixels from the two pairs around them. Other frame sizes are refused, never scaled.
#include "output/formats/quantel.h"

#include <algorithm>
#include <array>
#include <vector>

#include "output/formats/format_io.h"
#include "output/formats/rle.h"

namespace fbtrace::output {
namespace {

constexpr std::size_t frame_bytes(int height) {
    return static_cast<std::size_t>(kQuantelWidth) * static_cast<std::size_t>(height) * 2;
}

/// v rounded half up and clamped to 0 … 255: clamp(floor(v + 0.5), 0, 255), with the floor
/// of the values in between as a truncation (they are positive), a third of the writer's
/// time less. NaN gives 0.
std::uint8_t to_byte(double v) {
    const double t = v + 0.5;
    if (!(t > 0.0)) return 0;
    if (t >= 255.0) return 255;
    return static_cast<std::uint8_t>(static_cast<int>(t));
}

// Empty if a width × height image is a frame of this standard, else why not.
std::string size_problem(int width, int frame_height, int w, int h, std::string_view keyword,
                         std::string_view standard) {
    if (w == width && h == frame_height) return {};
    return cat("cannot write a ", w, " x ", h, " image as ", in_quotes(keyword), ": ", standard,
               " frame is exactly ", width, " x ", frame_height, " pixels (render at resolution ",
               width, " ", frame_height, ")");
}

bool write_frame(const fb::TypedImage& image, int height, std::string_view keyword,
                 std::string_view standard, ByteSink& sink) {
    const std::string problem =
        size_problem(kQuantelWidth, height, image.width, image.height, keyword, standard);
    if (!problem.empty()) {
        sink.fail(problem);
        return false;
    }
    if (!check_write_size(image, keyword, kQuantelWidth, height, "", sink)) return false;
    if (image.type != fb::DataTypeId::kRgb) {
        sink.fail(cat("internal error: ", in_quotes(keyword), " writes 8-bit RGB images only"));
        return false;
    }
    const std::size_t w = static_cast<std::size_t>(kQuantelWidth);
    // v / 255.0 for every 8-bit value: the same doubles as dividing, three divisions a pixel
    // fewer.
    static const std::array<double, 256> kUnit = [] {
        std::array<double, 256> unit{};
        for (std::size_t v = 0; v < unit.size(); ++v)
            unit[v] = static_cast<double>(v) / 255.0;
        return unit;
    }();
    // Rows top to bottom, each converted in parallel into its own buffer.
    const std::vector<std::vector<std::uint8_t>> rows = encode_items(
        static_cast<std::size_t>(height), [&](std::size_t i, std::vector<std::uint8_t>& out) {
            thread_local std::vector<double> luma, cb, cr;
            const int y = height - 1 - static_cast<int>(i);
            luma.resize(w);
            cb.resize(w);
            cr.resize(w);
            // The row's 8-bit R, G, B (the format's one type).
            const std::uint8_t* const rgb = image.bytes.data() + image.value_index(0, y, 0);
            for (std::size_t x = 0; x < w; ++x) {
                const double r = kUnit[rgb[3 * x]];
                const double g = kUnit[rgb[3 * x + 1]];
                const double b = kUnit[rgb[3 * x + 2]];
                const double l = 0.299 * r + 0.587 * g + 0.114 * b;
                luma[x] = 16.0 + 219.0 * l;
                cb[x] = 128.0 + 224.0 * (b - l) / 1.772;
                cr[x] = 128.0 + 224.0 * (r - l) / 1.402;
            }
            out.resize(2 * w);
            for (std::size_t x = 0; x < w; x += 2) {
                const std::size_t left = x == 0 ? 0 : x - 1;
                const auto filtered = [&](const std::vector<double>& c) {
                    return (c[left] + 2.0 * c[x] + c[x + 1]) / 4.0;
                };
                out[2 * x] = to_byte(filtered(cb));
                out[2 * x + 1] = to_byte(luma[x]);
                out[2 * x + 2] = to_byte(filtered(cr));
                out[2 * x + 3] = to_byte(luma[x + 1]);
            }
            return true;
        });
    for (const std::vector<std::uint8_t>& row : rows)
        sink.put_bytes(row);
    return sink.ok();
}

bool write_qntpal(const fb::TypedImage& image, const WriteOptions&, ByteSink& sink) {
    return write_frame(image, kQuantelPalHeight, "qntpal", "a PAL", sink);
}

bool write_qntntsc(const fb::TypedImage& image, const WriteOptions&, ByteSink& sink) {
    return write_frame(image, kQuantelNtscHeight, "qntntsc", "an NTSC", sink);
}

}  // namespace

std::optional<fb::TypedImage> read_quantel(std::span<const std::uint8_t> bytes,
                                           const std::string& path, std::string& error) {
    const ByteReader in(bytes, path, error);
    int height = 0;
    if (bytes.size() == frame_bytes(kQuantelPalHeight)) height = kQuantelPalHeight;
    if (bytes.size() == frame_bytes(kQuantelNtscHeight)) height = kQuantelNtscHeight;
    if (height == 0)
        return in.fail(std::min(bytes.size(), frame_bytes(kQuantelNtscHeight)),
                       cat("a Quantel frame has ", frame_bytes(kQuantelPalHeight),
                           " bytes (PAL, 720 x 576) or ", frame_bytes(kQuantelNtscHeight),
                           " bytes (NTSC, 720 x 486); this file has ", bytes.size()));
    fb::TypedImage image;
    image.allocate(fb::DataTypeId::kRgb, kQuantelWidth, height);
    const std::size_t pairs = static_cast<std::size_t>(kQuantelWidth) / 2;
    for (int row = 0; row < height; ++row) {
        const int y = height - 1 - row;
        const std::size_t line = static_cast<std::size_t>(row) * pairs * 4;
        for (std::size_t p = 0; p < pairs; ++p) {
            const std::size_t at = line + 4 * p;
            const std::size_t next = p + 1 < pairs ? at + 4 : at;
            for (std::size_t k = 0; k < 2; ++k) {
                // Even pixels carry their pair's chroma; odd ones lie halfway to the next pair.
                const double cb = k == 0 ? in.u8(at) : (in.u8(at) + in.u8(next)) / 2.0;
                const double cr = k == 0 ? in.u8(at + 2) : (in.u8(at + 2) + in.u8(next + 2)) / 2.0;
                const double l = (in.u8(at + 1 + 2 * k) - 16.0) / 219.0;
                const double pb = (cb - 128.0) / 224.0, pr = (cr - 128.0) / 224.0;
                const double r = l + 1.402 * pr;
                const double b = l + 1.772 * pb;
                const double g = (l - 0.299 * r - 0.114 * b) / 0.587;
                const int x = static_cast<int>(2 * p + k);
                image.set_uint(x, y, 0, to_byte(255.0 * r));
                image.set_uint(x, y, 1, to_byte(255.0 * g));
                image.set_uint(x, y, 2, to_byte(255.0 * b));
            }
        }
    }
    return image;
}

bool sniff_quantel(std::span<const std::uint8_t>) {
    return false;
}

bool qntpal_fits(int width, int height, fb::DataTypeId, std::string& why) {
    why = size_problem(kQuantelWidth, kQuantelPalHeight, width, height, "qntpal", "a PAL");
    return why.empty();
}

bool qntntsc_fits(int width, int height, fb::DataTypeId, std::string& why) {
    why = size_problem(kQuantelWidth, kQuantelNtscHeight, width, height, "qntntsc", "an NTSC");
    return why.empty();
}

// Headerless frames of one size; the reader tells PAL and NTSC apart by the file size. The
// 4:2:2 chroma keeps a smooth image's mean within 2 levels.
const FormatDesc& qntpal_format() {
    static const FormatDesc kRow = {
        .keyword = "qntpal",
        .extensions = {"qntpal", "yuv"},
        .types = {fb::DataTypeId::kRgb},
        .compression = "YUV",
        .line_order = LineOrder::kTopDown,
        .description = "Abekas/Quantel, PAL (720x576)",
        .max_dimension = kQuantelWidth,
        .encode = write_qntpal,
        .read = read_quantel,
        .sniff = sniff_quantel,
        .fits = qntpal_fits,
        .frame_size = {kQuantelWidth, kQuantelPalHeight},
        .lossy = {.mean_difference = 2.0},
    };
    return kRow;
}

const FormatDesc& qntntsc_format() {
    static const FormatDesc kRow = {
        .keyword = "qntntsc",
        .extensions = {"qntntsc"},
        .types = {fb::DataTypeId::kRgb},
        .compression = "YUV",
        .line_order = LineOrder::kTopDown,
        .description = "Abekas/Quantel, NTSC (720x486)",
        .max_dimension = kQuantelWidth,
        .encode = write_qntntsc,
        .read = read_quantel,
        .sniff = sniff_quantel,
        .fits = qntntsc_fits,
        .frame_size = {kQuantelWidth, kQuantelNtscHeight},
        .lossy = {.mean_difference = 2.0},
    };
    return kRow;
}

}  // namespace fbtrace::output
