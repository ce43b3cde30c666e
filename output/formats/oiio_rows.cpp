// The registry rows of the OpenImageIO-backed formats (jpg, tif, tifu, hdr, ppm, png, exr) and
// the trampolines their rows point to: each loads libfbtrace_oiio.so on first use and calls
// its writer, reader or layout there. Keywords, types, extensions and signatures need no
// OpenImageIO, so `--list-formats`, detection and validation never load the module.
#include <array>
#include <climits>
#include <string_view>

#include "output/formats/exr.h"
#include "output/formats/oiio_formats.h"
#include "output/formats/oiio_module.h"

namespace fbtrace::output {
namespace {

using fb::DataTypeId;

// The keyword each OiioFormat is written or read under, for messages (tga and bmp: their reader).
constexpr std::array<std::string_view, 8> kKeywords = {"jpg", "tif", "tifu", "hdr",
                                                       "ppm", "png", "tga",  "bmp"};

std::string_view keyword_of(OiioFormat f) {
    return kKeywords[static_cast<std::size_t>(f)];
}

/// The module, or nullptr with `sink` failed with why it cannot be loaded.
const OiioModule* module_for_write(std::string_view keyword, ByteSink& sink) {
    std::string error;
    const OiioModule* m = oiio_module(keyword, error);
    if (!m) sink.fail(error);
    return m;
}

/// The module, or nullptr with `error` = "path: why it cannot be loaded".
const OiioModule* module_for_read(std::string_view keyword, const std::string& path,
                                  std::string& error) {
    std::string why;
    const OiioModule* m = oiio_module(keyword, why);
    if (!m) error = path + ": " + why;
    return m;
}

/// The module, or nullptr: a layout nobody can read is the row's (the read then reports why).
const OiioModule* module_for_layout(std::string_view keyword) {
    std::string ignored;
    return oiio_module(keyword, ignored);
}

template <OiioFormat F>
bool write_oiio_image(const fb::TypedImage& image, const WriteOptions& options, ByteSink& sink) {
    const OiioModule* m = module_for_write(keyword_of(F), sink);
    return m && m->write(F, image, options, sink);
}

std::optional<FileLayout> tiff_layout_via_module(std::span<const std::uint8_t> bytes) {
    const OiioModule* m = module_for_layout("tif");
    return m ? m->tiff_layout(bytes) : std::nullopt;
}

bool write_exr_via_module(const fb::TypedImage& image, const WriteOptions& options,
                          ByteSink& sink) {
    const OiioModule* m = module_for_write("exr", sink);
    return m && m->write_exr(image, options, sink);
}

bool write_exr_layers_via_module(std::span<const Layer> layers, const WriteOptions& options,
                                 ByteSink& sink) {
    const OiioModule* m = module_for_write("exr", sink);
    return m && m->write_exr_layers(layers, options, sink);
}

std::optional<fb::TypedImage> read_exr_via_module(std::span<const std::uint8_t> bytes,
                                                  const std::string& path, std::string& error) {
    const OiioModule* m = module_for_read("exr", path, error);
    return m ? m->read_exr(bytes, path, error) : std::nullopt;
}

std::optional<std::vector<ImageLayer>> read_exr_layers_via_module(
    std::span<const std::uint8_t> bytes, const std::string& path, std::string& error) {
    const OiioModule* m = module_for_read("exr", path, error);
    return m ? m->read_exr_layers(bytes, path, error) : std::nullopt;
}

std::optional<FileLayout> exr_layout_via_module(std::span<const std::uint8_t> bytes) {
    if (!sniff_exr(bytes)) return std::nullopt;
    const OiioModule* m = module_for_layout("exr");
    return m ? m->exr_layout(bytes) : std::nullopt;
}

/// The fields every format OpenImageIO writes and reads shares, added to `row`.
template <OiioFormat F>
FormatDesc oiio_row(FormatDesc row) {
    row.max_dimension = row.max_dimension == 0 ? INT_MAX : row.max_dimension;
    row.encode = write_oiio_image<F>;
    row.read = read_oiio_image<F>;
    row.sniff = sniff_oiio_image<F>;
    row.library_bytes = true;
    row.library_reads = true;
    return row;
}

}  // namespace

std::optional<fb::TypedImage> read_through_module(OiioFormat f, std::span<const std::uint8_t> bytes,
                                                  const std::string& path, std::string& error) {
    const OiioModule* m = module_for_read(keyword_of(f), path, error);
    return m ? m->read(f, bytes, path, error) : std::nullopt;
}

const FormatDesc& jpg_format() {
    static const FormatDesc kRow = oiio_row<OiioFormat::kJpg>({
        .keyword = "jpg",
        .extensions = {"jpg", "jpeg"},
        .types = {DataTypeId::kRgb},
        .compression = "JPEG",
        .line_order = LineOrder::kTopDown,
        .description = "JFIF picture (quality 1-100, default 90)",
        .max_dimension = kJpegMaxDimension,
        .takes_quality = true,
        .takes_dpi = true,
        .lossy = {.max_difference = 3},
    });
    return kRow;
}

const FormatDesc& tif_format() {
    static const FormatDesc kRow = oiio_row<OiioFormat::kTif>({
        .keyword = "tif",
        .extensions = {"tif", "tiff"},
        .types = {DataTypeId::kRgba, DataTypeId::kRgba16, DataTypeId::kRgb, DataTypeId::kRgb16,
                  DataTypeId::kRgbe},
        .compression = "RLE",
        .line_order = LineOrder::kTopDown,
        .description = "8-bit or 16-bit RGBA or RGB TIFF, PackBits",
        .layout = tiff_layout_via_module,
        .takes_dpi = true,
    });
    return kRow;
}

// One TIFF reader for both tif and tifu.
const FormatDesc& tifu_format() {
    static const FormatDesc kRow = [] {
        FormatDesc row = oiio_row<OiioFormat::kTifu>({
            .keyword = "tifu",
            .extensions = {},
            .types = {DataTypeId::kRgba, DataTypeId::kRgba16, DataTypeId::kRgbaFp, DataTypeId::kRgb,
                      DataTypeId::kRgb16, DataTypeId::kRgbFp, DataTypeId::kRgbe},
            .compression = "--",
            .line_order = LineOrder::kTopDown,
            .description = "8-bit, 16-bit or floating-point RGBA or RGB TIFF, uncompressed",
            .layout = tiff_layout_via_module,
            .takes_dpi = true,
        });
        row.read = read_oiio_image<OiioFormat::kTif>;
        row.sniff = sniff_oiio_image<OiioFormat::kTif>;
        return row;
    }();
    return kRow;
}

const FormatDesc& hdr_format() {
    static const FormatDesc kRow = oiio_row<OiioFormat::kHdr>({
        .keyword = "hdr",
        .extensions = {"hdr", "rgbe"},
        .types = {DataTypeId::kRgbe},
        .compression = "RLE",
        .line_order = LineOrder::kTopDown,
        .description = "Radiance high dynamic range color",
    });
    return kRow;
}

const FormatDesc& ppm_format() {
    static const FormatDesc kRow = oiio_row<OiioFormat::kPpm>({
        .keyword = "ppm",
        .extensions = {"ppm", "pnm"},
        .types = {DataTypeId::kRgb},
        .compression = "--",
        .line_order = LineOrder::kTopDown,
        .description = "Portable pixmap, 8-bit P6 binary",
    });
    return kRow;
}

const FormatDesc& png_format() {
    static const FormatDesc kRow = oiio_row<OiioFormat::kPng>({
        .keyword = "png",
        .extensions = {"png"},
        .types = {DataTypeId::kRgb, DataTypeId::kRgba, DataTypeId::kRgb16, DataTypeId::kRgba16,
                  DataTypeId::kRgbe},
        .compression = "Deflate",
        .line_order = LineOrder::kTopDown,
        .description = "PNG, 8-bit or 16-bit RGB or RGBA (beyond the seed)",
        .alpha = AlphaStore::kUnassociated,
        .takes_quality = true,
        .takes_dpi = true,
    });
    return kRow;
}

const FormatDesc& exr_format() {
    static const FormatDesc kRow = {
        .keyword = "exr",
        .extensions = {"exr"},
        .types = {DataTypeId::kRgbaH,
                  DataTypeId::kRgbaFp,
                  DataTypeId::kRgba,
                  DataTypeId::kRgba16,
                  DataTypeId::kRgbH,
                  DataTypeId::kRgbFp,
                  DataTypeId::kRgb,
                  DataTypeId::kRgb16,
                  DataTypeId::kRgbe,
                  DataTypeId::kA,
                  DataTypeId::kA16,
                  DataTypeId::kAFp,
                  DataTypeId::kZ,
                  DataTypeId::kN,
                  DataTypeId::kM,
                  DataTypeId::kTag,
                  DataTypeId::kCoverage,
                  DataTypeId::kCryptoObject,
                  DataTypeId::kCryptoMaterial,
                  DataTypeId::kCryptoLabel,
                  DataTypeId::kDeep},
        .compression = "PIZ",
        .line_order = LineOrder::kTopDown,
        .description = "OpenEXR, several buffers a file (beyond the seed)",
        .max_dimension = INT_MAX,
        .encode = write_exr_via_module,
        .read = read_exr_via_module,
        .sniff = sniff_exr,
        .multi_type = true,
        .alpha = AlphaStore::kAssociated,
        .compress_modes = exr_compress_modes(),
        .encode_layers = write_exr_layers_via_module,
        .channel_names = exr_channel_names,
        .read_layers = read_exr_layers_via_module,
        .layout = exr_layout_via_module,
        .library_bytes = true,
        .takes_infinite = true,
        .library_reads = true,
    };
    return kRow;
}

}  // namespace fbtrace::output
