// The mental images image formats: ct, st, vt, wt, zt, nt, mt, tt, bit, ht.
//
// Format reference: mental ray 3.1 manual §1.27 "Output Shaders" (the file-format and
// data-type tables and the paragraph on mental images formats); our decisions in SPEC.md §5
// (wt magic 16, bit packing).
//
//   offset  size  field     byte order / value
//   0       1     magic     ct 3 (rgba, rgbe), 6 (rgba_16), 11 (rgba_fp); st 4 (a), 7 (a_16),
//                           15 (a_fp, coverage); vt 5; wt 16 (5 also read); zt 8; nt 9;
//                           tt 10; mt 12; bit 13; ht 14
//   1       1     0
//   2       2     width     unsigned, big-endian
//   4       2     height    unsigned, big-endian
//   6       2     0, 0      reserved
//   8       ...   pixels    from the lower-left corner, rows bottom to top, components
//                           interleaved (RGBA, XYZ, UV), each big-endian: u8, u16, IEEE f32
//                           or u32 (tt); ht: R, G, B, E bytes; bit: 1 bit a pixel, the
//                           leftmost pixel in the most significant bit, each row padded
//                           with zero bits to a whole byte
#include "output/formats/mi_image.h"

#include <array>
#include <bit>
#include <cstring>
#include <utility>

#include "framebuffers/base/checked.h"
#include "output/formats/format_io.h"
#include "output/message.h"

namespace fbtrace::output {
namespace {

using fb::DataTypeId;

constexpr std::size_t kHeaderSize = 8;

/// One mental images format keyword, in kKeywords' order.
enum class MiFormat : std::uint8_t { kCt, kSt, kVt, kWt, kZt, kNt, kMt, kTt, kBit, kHt };

enum class Direction : std::uint8_t { kBoth, kWriteOnly, kReadOnly };

/// One magic number of one format and the type it holds.
struct MiMagic {
    MiFormat format;
    std::uint8_t magic;
    DataTypeId type;
    Direction direction;
};

constexpr std::array<MiMagic, 17> kMagics = {{
    {MiFormat::kCt, 3, DataTypeId::kRgba, Direction::kBoth},
    // RGBE bytes stored as RGBA (seed: RGBE "in any 8-bit RGBA format"); read back as rgba.
    {MiFormat::kCt, 3, DataTypeId::kRgbe, Direction::kWriteOnly},
    {MiFormat::kCt, 6, DataTypeId::kRgba16, Direction::kBoth},
    {MiFormat::kCt, 11, DataTypeId::kRgbaFp, Direction::kBoth},
    {MiFormat::kSt, 4, DataTypeId::kA, Direction::kBoth},
    {MiFormat::kSt, 7, DataTypeId::kA16, Direction::kBoth},
    {MiFormat::kSt, 15, DataTypeId::kAFp, Direction::kBoth},
    // Coverage is written as float alpha; nothing in the file tells it apart (read as a_fp).
    {MiFormat::kSt, 15, DataTypeId::kCoverage, Direction::kWriteOnly},
    {MiFormat::kVt, 5, DataTypeId::kVta, Direction::kBoth},
    // The seed prints 5 for wt too; we write 16 and read both (SPEC.md §5).
    {MiFormat::kWt, 16, DataTypeId::kVts, Direction::kBoth},
    {MiFormat::kWt, 5, DataTypeId::kVts, Direction::kReadOnly},
    {MiFormat::kZt, 8, DataTypeId::kZ, Direction::kBoth},
    {MiFormat::kNt, 9, DataTypeId::kN, Direction::kBoth},
    {MiFormat::kTt, 10, DataTypeId::kTag, Direction::kBoth},
    {MiFormat::kMt, 12, DataTypeId::kM, Direction::kBoth},
    {MiFormat::kBit, 13, DataTypeId::kBit, Direction::kBoth},
    {MiFormat::kHt, 14, DataTypeId::kRgbe, Direction::kBoth},
}};

constexpr std::array<std::string_view, 10> kKeywords = {"ct", "st", "vt", "wt",  "zt",
                                                        "nt", "mt", "tt", "bit", "ht"};

std::string keyword(MiFormat f) {
    return in_quotes(kKeywords[static_cast<std::size_t>(f)]);
}

const MiMagic* magic_for_write(MiFormat f, DataTypeId t) {
    // s, s_16, s_fp write the files of a, a_16, a_fp (the seed's synonyms).
    for (const MiMagic& m : kMagics)
        if (m.format == f && m.type == fb::canonical_type(t) && m.direction != Direction::kReadOnly)
            return &m;
    return nullptr;
}

const MiMagic* magic_for_read(MiFormat f, std::uint8_t magic) {
    for (const MiMagic& m : kMagics)
        if (m.format == f && m.magic == magic && m.direction != Direction::kWriteOnly) return &m;
    return nullptr;
}

/// Bytes of one stored row: components × bytes, or a bit per pixel rounded up to bytes.
std::optional<std::size_t> row_bytes(DataTypeId t, int width) {
    const fb::DataTypeDesc& d = fb::data_type(t);
    if (d.component == fb::ComponentType::kBit) return (static_cast<std::size_t>(width) + 7) / 8;
    return checked_image_size(width, 1,
                              static_cast<std::size_t>(d.components) *
                                  static_cast<std::size_t>(fb::component_bytes(d.component)));
}

std::uint16_t be16(std::span<const std::uint8_t> b, std::size_t at) {
    return static_cast<std::uint16_t>(b[at] << 8 | b[at + 1]);
}

/// Copies `count` values of `size` bytes between host order and big-endian (the same swap
/// both ways). Floats travel as their bit patterns.
void swap_to_big_endian(const std::uint8_t* from, std::uint8_t* to, std::size_t count, int size) {
    if (size == 1 || std::endian::native == std::endian::big) {
        std::memcpy(to, from, count * static_cast<std::size_t>(size));
        return;
    }
    if (size == 2) {
        for (std::size_t i = 0; i < count; ++i) {
            std::uint16_t v;
            std::memcpy(&v, from + 2 * i, 2);
            v = __builtin_bswap16(v);
            std::memcpy(to + 2 * i, &v, 2);
        }
        return;
    }
    for (std::size_t i = 0; i < count; ++i) {
        std::uint32_t v;
        std::memcpy(&v, from + 4 * i, 4);
        v = __builtin_bswap32(v);
        std::memcpy(to + 4 * i, &v, 4);
    }
}

/// The values of row `y` of `image`: its first byte and how many values it has.
std::pair<std::size_t, std::size_t> row_values(const fb::TypedImage& image, int y) {
    const std::size_t count = static_cast<std::size_t>(image.width) * image.components();
    const std::size_t size = static_cast<std::size_t>(fb::component_bytes(image.component()));
    return {static_cast<std::size_t>(y) * count * size, count};
}

/// One row of `image` as the file stores it.
void encode_row(const fb::TypedImage& image, int y, std::vector<std::uint8_t>& row) {
    if (image.component() == fb::ComponentType::kBit) {
        // One byte a pixel in the image, eight pixels a byte in the file, MSB first.
        const std::uint8_t* in = image.bytes.data() + static_cast<std::size_t>(y) * image.width;
        const std::size_t w = static_cast<std::size_t>(image.width);
        for (std::size_t b = 0; b < row.size(); ++b) {
            std::uint8_t v = 0;
            for (std::size_t k = 0; k < 8; ++k) {
                const std::size_t x = 8 * b + k;
                v = static_cast<std::uint8_t>(v << 1 | (x < w && in[x] != 0 ? 1 : 0));
            }
            row[b] = v;
        }
        return;
    }
    const auto [at, count] = row_values(image, y);
    swap_to_big_endian(image.bytes.data() + at, row.data(), count,
                       fb::component_bytes(image.component()));
}

/// Fills row `y` of `image` from the file's bytes.
void decode_row(std::span<const std::uint8_t> row, int y, fb::TypedImage& image) {
    if (image.component() == fb::ComponentType::kBit) {
        for (int x = 0; x < image.width; ++x)
            image.set_uint(x, y, 0, (row[static_cast<std::size_t>(x) / 8] >> (7 - x % 8)) & 1u);
        return;
    }
    const auto [at, count] = row_values(image, y);
    swap_to_big_endian(row.data(), image.bytes.data() + at, count,
                       fb::component_bytes(image.component()));
}

bool write_mi(MiFormat f, const fb::TypedImage& image, ByteSink& sink) {
    // The registry's check let only the row's types through: each has a magic number.
    const MiMagic* m = magic_for_write(f, image.type);
    if (!m) {
        sink.fail("internal error: no mental images magic number for type " +
                  in_quotes(fb::data_type(image.type).name));
        return false;
    }
    if (image.width < 1 || image.height < 1 || image.width > kMiMaxDimension ||
        image.height > kMiMaxDimension) {
        std::string e = "cannot write a " + std::to_string(image.width);
        e += " x " + std::to_string(image.height) + " image as " + keyword(f);
        e += ": mental images formats hold 1 to 65535 pixels in each direction";
        sink.fail(e);
        return false;
    }
    const std::optional<std::size_t> values =
        checked_image_size(image.width, image.height, static_cast<std::size_t>(image.components()));
    if (!values || *values * static_cast<std::size_t>(fb::component_bytes(image.component())) !=
                       image.bytes.size()) {
        sink.fail("internal error: the image's pixel buffer does not match its size");
        return false;
    }
    sink.put_u8(m->magic);
    sink.put_u8(0);
    sink.put_u16_be(static_cast<std::uint16_t>(image.width));
    sink.put_u16_be(static_cast<std::uint16_t>(image.height));
    sink.put_u8(0);
    sink.put_u8(0);
    // TypedImage rows are bottom-up already: the file's order.
    std::vector<std::uint8_t> row(*row_bytes(image.type, image.width));
    for (int y = 0; y < image.height && sink.ok(); ++y) {
        encode_row(image, y, row);
        sink.put_bytes(row);
    }
    return sink.ok();
}

std::optional<fb::TypedImage> read_mi(MiFormat f, std::span<const std::uint8_t> bytes,
                                      const std::string& path, std::string& error) {
    const ByteReader in(bytes, path, error);
    if (in.size() < kHeaderSize) {
        std::string e = "file truncated: " + std::to_string(in.size());
        e += " bytes, a mental images header has 8";
        return in.fail(in.size(), e);
    }
    const MiMagic* m = magic_for_read(f, in.u8(0));
    if (!m) {
        for (const MiMagic& other : kMagics)
            if (other.magic == in.u8(0) && other.direction != Direction::kWriteOnly) {
                std::string e = "mental images magic " + std::to_string(in.u8(0));
                e += " is a " + keyword(other.format) + " file, not " + keyword(f);
                return in.fail(0, e);
            }
        return in.fail(0, "unknown mental images magic " + std::to_string(in.u8(0)));
    }
    for (std::size_t at : {std::size_t{1}, std::size_t{6}, std::size_t{7}})
        if (in.u8(at) != 0)
            return in.fail(at, "expected 0 in the header, found " + std::to_string(in.u8(at)));
    const int width = in.u16_be(2);
    const int height = in.u16_be(4);
    if (width == 0) return in.fail(2, "zero width");
    if (height == 0) return in.fail(4, "zero height");
    const std::size_t row = *row_bytes(m->type, width);
    const std::optional<std::size_t> data = checked_mul(row, static_cast<std::size_t>(height));
    const std::optional<std::size_t> need = data ? checked_add(*data, kHeaderSize) : data;
    if (!need) return in.fail(2, "image size overflows");
    if (in.size() < *need) {
        std::string e = "file truncated: " + std::to_string(width) + " x " + std::to_string(height);
        e += " pixels of type ";
        e += in_quotes(fb::data_type(m->type).name);
        e += " need " + std::to_string(*need) + " bytes, the file has ";
        e += std::to_string(in.size());
        return in.fail(in.size(), e);
    }
    // Bytes after the pixels are ignored (SPEC.md is silent; the header says what is image).
    fb::TypedImage image;
    image.allocate(m->type, width, height);
    for (int y = 0; y < height; ++y)
        decode_row(in.span(kHeaderSize + static_cast<std::size_t>(y) * row, row), y, image);
    return image;
}

bool sniff_mi(MiFormat f, std::span<const std::uint8_t> head) {
    return head.size() >= kHeaderSize && magic_for_read(f, head[0]) && head[1] == 0 &&
           head[6] == 0 && head[7] == 0 && be16(head, 2) != 0 && be16(head, 4) != 0;
}

template <MiFormat F>
bool write_mi_image(const fb::TypedImage& image, const WriteOptions&, ByteSink& sink) {
    return write_mi(F, image, sink);
}

template <MiFormat F>
std::optional<fb::TypedImage> read_mi_image(std::span<const std::uint8_t> bytes,
                                            const std::string& path, std::string& error) {
    return read_mi(F, bytes, path, error);
}

template <MiFormat F>
bool sniff_mi_image(std::span<const std::uint8_t> head) {
    return sniff_mi(F, head);
}

/// A mental images row: every one is uncompressed, bottom to top, 65535 pixels a side at most.
template <MiFormat F>
FormatDesc mi_row(std::vector<DataTypeId> types, std::string_view description) {
    return {
        .keyword = kKeywords[static_cast<std::size_t>(F)],
        .extensions = {kKeywords[static_cast<std::size_t>(F)]},
        .types = std::move(types),
        .compression = "--",
        .line_order = LineOrder::kBottomUp,
        .description = description,
        .max_dimension = kMiMaxDimension,
        .encode = write_mi_image<F>,
        .read = read_mi_image<F>,
        .sniff = sniff_mi_image<F>,
    };
}

}  // namespace

// The seed's descriptions, with the magic numbers in parentheses.
const FormatDesc& ct_format() {
    static const FormatDesc kRow = mi_row<MiFormat::kCt>(
        {DataTypeId::kRgba, DataTypeId::kRgba16, DataTypeId::kRgbaFp, DataTypeId::kRgbe},
        "mental images 8-bit, 16-bit or floating-point color (3, 6, 11)");
    return kRow;
}

const FormatDesc& st_format() {
    static const FormatDesc kRow = mi_row<MiFormat::kSt>(
        {DataTypeId::kA, DataTypeId::kA16, DataTypeId::kAFp, DataTypeId::kCoverage},
        "mental images 8-bit, 16-bit or floating-point alpha, coverage (4, 7, 15)");
    return kRow;
}

const FormatDesc& vt_format() {
    static const FormatDesc kRow =
        mi_row<MiFormat::kVt>({DataTypeId::kVta}, "mental images alpha basis vectors (5)");
    return kRow;
}

const FormatDesc& wt_format() {
    static const FormatDesc kRow =
        mi_row<MiFormat::kWt>({DataTypeId::kVts}, "mental images intensity basis vectors (16)");
    return kRow;
}

const FormatDesc& zt_format() {
    static const FormatDesc kRow =
        mi_row<MiFormat::kZt>({DataTypeId::kZ}, "mental images depth map (8)");
    return kRow;
}

const FormatDesc& nt_format() {
    static const FormatDesc kRow =
        mi_row<MiFormat::kNt>({DataTypeId::kN}, "mental images normal-vector map (9)");
    return kRow;
}

const FormatDesc& mt_format() {
    static const FormatDesc kRow =
        mi_row<MiFormat::kMt>({DataTypeId::kM}, "mental images motion-vector map (12)");
    return kRow;
}

// The seed calls tt a "normal-vector map", a slip: it holds labels.
const FormatDesc& tt_format() {
    static const FormatDesc kRow =
        mi_row<MiFormat::kTt>({DataTypeId::kTag}, "mental images label map (10)");
    return kRow;
}

const FormatDesc& bit_format() {
    static const FormatDesc kRow =
        mi_row<MiFormat::kBit>({DataTypeId::kBit}, "mental images mask bitmap (13)");
    return kRow;
}

const FormatDesc& ht_format() {
    static const FormatDesc kRow = mi_row<MiFormat::kHt>(
        {DataTypeId::kRgbe}, "mental images high dynamic range color, RGBE (14)");
    return kRow;
}

}  // namespace fbtrace::output
