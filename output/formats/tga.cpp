// The Targa writer (`tga`): type 2 (uncompressed true colour), 32 bits a pixel (24 for an
// image without alpha), with the Targa 2.0 extension area and footer, whose attributes type
// records the alpha association.
//
// Format reference: Truevision TGA File Format Specification 2.0 (1991): the header, "Image
// Descriptor" byte (field 5.6), the extension area (attributes type, byte 494) and the footer;
// FORMATS.md "Targa". All fields little-endian.
//
//   offset  size  field                       value
//   0       1     ID length                   0
//   1       1     colour map type             0 (none)
//   2       1     image type                  2 (uncompressed true colour)
//   3       5     colour map specification    0
//   8       2     x origin, y origin          0, 0
//   12      2     width                       1..65535
//   14      2     height                      1..65535
//   16      1     pixel depth                 32 (rgba, rgbe), 24 (rgb)
//   17      1     image descriptor            0x08: 8 alpha bits (0 for rgb); origin bits 4, 5
//                                             clear = bottom-left, rows bottom to top (as we
//                                             store them)
//   18      w·h·4 pixels                      B, G, R, A bytes (B, G, R for rgb) from the
//                                             lower-left corner
//   then    495   extension area              size 495 (u16) at +0, everything else 0 but the
//                                             attributes type at +494: 3 straight alpha,
//                                             4 premultiplied, 2 "undefined, retain" (RGBE),
//                                             0 no alpha (rgb)
//   then    26    footer                      extension offset (u32), developer offset 0 (u32),
//                                             "TRUEVISION-XFILE", ".", 0
#include "output/formats/tga.h"

#include "output/formats/oiio_formats.h"

#include <array>
#include <cstring>
#include <vector>

namespace fbtrace::output {
namespace {

constexpr std::size_t kHeaderSize = 18;
constexpr std::uint16_t kExtensionSize = 495;
constexpr std::uint8_t kDescriptor = 0x08;  // 8 attribute (alpha) bits, bottom-left origin
constexpr std::uint8_t kAttrNoAlpha = 0;
constexpr std::uint8_t kAttrUndefinedRetain = 2;
constexpr std::uint8_t kAttrStraight = 3;
constexpr std::uint8_t kAttrPremultiplied = 4;
constexpr std::uint8_t kTopOriginBit = 0x20;  // descriptor bit 5: the first row is the top one

/// Compression of each image type (field 3): 1-3 raw, 9-11 their run-length variants.
struct ImageType {
    std::uint8_t code;
    std::string_view compression;
};
constexpr std::array<ImageType, 6> kImageTypes = {
    {{1, "--"}, {2, "--"}, {3, "--"}, {9, "RLE"}, {10, "RLE"}, {11, "RLE"}}};

/// Bytes a pixel: B, G, R for rgb; B, G, R, A for rgba and rgbe.
std::size_t pixel_bytes(fb::DataTypeId type) {
    return type == fb::DataTypeId::kRgb ? 3 : 4;
}

}  // namespace

bool tga_fits(int width, int height, fb::DataTypeId type, std::string& why) {
    // The footer's extension offset is 32-bit: header and pixels must end below 4 GiB.
    const std::uint64_t end =
        kHeaderSize + static_cast<std::uint64_t>(width) * height * pixel_bytes(type);
    if (end <= 0xffffffffu) return true;
    why = "\"tga\" cannot hold a " + std::to_string(width);
    why += 'x';
    why += std::to_string(height);
    why += " image: its footer's 32-bit extension offset limits the file to 4 GiB";
    return false;
}

std::optional<FileLayout> tga_layout(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < kHeaderSize) return std::nullopt;
    for (const ImageType& t : kImageTypes)
        if (t.code == bytes[2])
            return FileLayout{
                (bytes[17] & kTopOriginBit) ? LineOrder::kTopDown : LineOrder::kBottomUp,
                std::string(t.compression)};
    return std::nullopt;
}

namespace {

bool write_tga(const fb::TypedImage& image, const WriteOptions& options, ByteSink& sink) {
    if (image.width < 1 || image.height < 1 || image.width > kTgaMaxDimension ||
        image.height > kTgaMaxDimension) {
        std::string e = "cannot write a " + std::to_string(image.width);
        e += " x " + std::to_string(image.height);
        e += " image as \"tga\": Targa holds 1 to 65535 pixels in each direction";
        sink.fail(e);
        return false;
    }
    std::string why;
    if (!tga_fits(image.width, image.height, image.type, why)) {
        sink.fail(why);
        return false;
    }
    std::array<std::uint8_t, kHeaderSize> header{};
    header[2] = 2;
    header[12] = static_cast<std::uint8_t>(image.width);
    header[13] = static_cast<std::uint8_t>(image.width >> 8);
    header[14] = static_cast<std::uint8_t>(image.height);
    header[15] = static_cast<std::uint8_t>(image.height >> 8);
    const std::size_t bytes = pixel_bytes(image.type);
    const bool alpha = bytes == 4;
    header[16] = static_cast<std::uint8_t>(bytes * 8);
    header[17] = alpha ? kDescriptor : 0;
    sink.put_bytes(header);
    // Rows bottom to top, as TypedImage keeps them; RGB(A) -> BGR(A).
    const std::size_t row_bytes = static_cast<std::size_t>(image.width) * bytes;
    std::vector<std::uint8_t> row(row_bytes);
    for (int y = 0; y < image.height && sink.ok(); ++y) {
        const std::uint8_t* in = image.bytes.data() + static_cast<std::size_t>(y) * row_bytes;
        for (std::size_t i = 0; i < row_bytes; i += bytes) {
            row[i] = in[i + 2];
            row[i + 1] = in[i + 1];
            row[i + 2] = in[i];
            if (alpha) row[i + 3] = in[i + 3];
        }
        sink.put_bytes(row);
    }
    const std::size_t extension_offset = sink.size();
    std::array<std::uint8_t, kExtensionSize> extension{};
    extension[0] = static_cast<std::uint8_t>(kExtensionSize);
    extension[1] = static_cast<std::uint8_t>(kExtensionSize >> 8);
    extension[494] = !alpha                                ? kAttrNoAlpha
                     : image.type == fb::DataTypeId::kRgbe ? kAttrUndefinedRetain
                     : options.premultiplied               ? kAttrPremultiplied
                                                           : kAttrStraight;
    sink.put_bytes(extension);
    sink.put_u32_le(static_cast<std::uint32_t>(extension_offset));
    sink.put_u32_le(0);
    static constexpr char kSignature[] = "TRUEVISION-XFILE.";
    sink.put_bytes(kSignature, sizeof kSignature);  // with its terminating 0
    return sink.ok();
}

}  // namespace

// No signature: recognised by its extension.
const FormatDesc& tga_format() {
    static const FormatDesc kRow = {
        .keyword = "tga",
        .extensions = {"tga"},
        .types = {fb::DataTypeId::kRgba, fb::DataTypeId::kRgbe, fb::DataTypeId::kRgb},
        .compression = "--",
        .line_order = LineOrder::kBottomUp,
        .description = "Targa color, 32-bit (24-bit rgb) uncompressed",
        .max_dimension = kTgaMaxDimension,
        .encode = write_tga,
        .read = read_oiio_image<OiioFormat::kTga>,
        .sniff = nullptr,
        .fits = tga_fits,
        .layout = tga_layout,
        .library_reads = true,
    };
    return kRow;
}

}  // namespace fbtrace::output
