// The formats written through OpenImageIO 2.4: jpg, tif, tifu, hdr, ppm, png; and the OIIO
// reader of those and of the hand-written tga and bmp.
//
// Format references: JFIF 1.02 and ITU T.81 (jpg); TIFF 6.0 §9 PackBits, §18 ExtraSamples,
// Adobe TIFF Technical Note 3 (SampleFormat 3 = IEEE float); Radiance "picture file format"
// (hdr, FORMATS.md "Radiance HDR"); netpbm ppm(5) (P6); PNG (ISO/IEC 15948) §11.2.2 (alpha is
// never premultiplied). OIIO writes the headers; what we ask of it:
//
//   format  plugin  rows       what we set                                 byte order
//   jpg     jpeg    top-down   Compression jpeg:<quality, 90>, 4:4:4       big-endian (JFIF)
//   tif     tiff    top-down   Compression 32773 PackBits; ExtraSamples    host (II on x86)
//   tifu    tiff    top-down   Compression 1 none; float: SampleFormat 3   host (II on x86)
//   hdr     hdr     top-down   -Y h +X w, FORMAT=32-bit_rle_rgbe, RLE rows bytes
//   ppm     pnm     top-down   P6, maxval 255                              bytes
//   png     png     top-down   colour type 2 / 6, bit depth 8 / 16         big-endian
//
// TIFF ExtraSamples of 4-channel files: 1 (associated alpha) when the colour is premultiplied,
// 2 (unassociated) when `premultiply off`, 0 (unspecified data) for RGBE bytes in RGBA. PNG
// holds RGBE bytes as an 8-bit RGBA image, the exponent in the alpha sample.
// DateTime is written empty: the same render gives the same bytes (docs/formats.md).
#include "output/formats/oiio_module.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstring>
#include <string_view>
#include <vector>

#include "framebuffers/base/checked.h"
#include "framebuffers/convert.h"
#include "output/formats/oiio_common.h"

namespace fbtrace::output {
namespace {

using fb::DataTypeId;

constexpr int kDefaultJpegQuality = 90;
// Above this many bytes of pixels a TIFF is written as BigTIFF (classic offsets are 32-bit).
constexpr std::uint64_t kBigTiffBytes = 0xF0000000u;

/// What OIIO needs to know about one of our formats (the signatures are in oiio_shared.cpp).
struct OiioDesc {
    OiioFormat format;
    const char* plugin;
    const char* compression;  // TIFF's "compression" attribute, or nullptr
};

constexpr std::array<OiioDesc, 8> kOiio = {{
    {OiioFormat::kJpg, "jpeg", nullptr},
    {OiioFormat::kTif, "tiff", "packbits"},
    {OiioFormat::kTifu, "tiff", "none"},
    {OiioFormat::kHdr, "hdr", nullptr},
    {OiioFormat::kPpm, "pnm", nullptr},
    {OiioFormat::kPng, "png", nullptr},
    {OiioFormat::kTga, "targa", nullptr},
    {OiioFormat::kBmp, "bmp", nullptr},
}};

constexpr bool table_in_order() {
    for (std::size_t i = 0; i < kOiio.size(); ++i)
        if (static_cast<std::size_t>(kOiio[i].format) != i) return false;
    return true;
}
static_assert(table_in_order(), "kOiio must be in OiioFormat order");

const OiioDesc& desc(OiioFormat f) {
    return kOiio[static_cast<std::size_t>(f)];
}

/// The spec every format starts from: size, channels, no capture date, and the resolution a
/// `dpi` option gives (TIFF's XResolution, PNG's pHYs, JFIF's density). RGBE's fourth byte is
/// an exponent, not alpha: no alpha channel, so OIIO never (un)premultiplies the bytes.
OIIO::ImageSpec base_spec(const fb::TypedImage& image, OIIO::TypeDesc format,
                          const WriteOptions& options) {
    OIIO::ImageSpec spec(image.width, image.height, image.components(), format);
    if (options.dpi) {
        spec.attribute("XResolution", static_cast<float>(*options.dpi));
        spec.attribute("YResolution", static_cast<float>(*options.dpi));
        spec.attribute("ResolutionUnit", "in");
    }
    spec.alpha_channel = image.components() == 4 && image.type != DataTypeId::kRgbe ? 3 : -1;
    spec.attribute("DateTime", "");
    return spec;
}

bool write_tiff(const OiioDesc& d, const fb::TypedImage& image, const WriteOptions& o,
                ByteSink& sink) {
    OIIO::ImageSpec spec = base_spec(image, oiio::type_of(image.component()), o);
    spec.attribute("compression", d.compression);
    // RGBE (no alpha channel in the spec) gets ExtraSamples 0: the fourth byte is an exponent.
    if (image.type != DataTypeId::kRgbe && image.components() == 4 && !o.premultiplied)
        spec.attribute("oiio:UnassociatedAlpha", 1);
    if (image.bytes.size() >= kBigTiffBytes) spec.attribute("tiff:bigtiff", 1);
    return oiio::write_memory(
        d.plugin, spec, [&](OIIO::ImageOutput& out) { return oiio::write_rows(out, image); }, sink);
}

bool write_hdr(const OiioDesc& d, const fb::TypedImage& image, ByteSink& sink) {
    // OIIO encodes floats; our RGBE bytes decode to floats that re-encode to the same bytes.
    fb::TypedImage rgb;
    rgb.allocate(DataTypeId::kRgbFp, image.width, image.height);
    const std::size_t pixels = static_cast<std::size_t>(image.width) * image.height;
    for (std::size_t i = 0; i < pixels; ++i) {
        float f[3];
        fb::rgbe_decode(&image.bytes[4 * i], f);
        std::memcpy(&rgb.bytes[12 * i], f, sizeof f);
    }
    OIIO::ImageSpec spec = base_spec(rgb, OIIO::TypeDesc::FLOAT, WriteOptions{});
    return oiio::write_memory(
        d.plugin, spec, [&](OIIO::ImageOutput& out) { return oiio::write_rows(out, rgb); }, sink);
}

/// The colour type of `components` (1 and 2 are widened to 3 and 4) of component type `c`.
std::optional<DataTypeId> colour_type(int components, fb::ComponentType c) {
    using C = fb::ComponentType;
    struct Row {
        C component;
        DataTypeId rgb;
        DataTypeId rgba;
    };
    constexpr std::array<Row, 4> kTypes = {{
        {C::kU8, DataTypeId::kRgb, DataTypeId::kRgba},
        {C::kU16, DataTypeId::kRgb16, DataTypeId::kRgba16},
        {C::kHalf, DataTypeId::kRgbH, DataTypeId::kRgbaH},
        {C::kFloat, DataTypeId::kRgbFp, DataTypeId::kRgbaFp},
    }};
    for (const Row& r : kTypes)
        if (r.component == c) return components == 1 || components == 3 ? r.rgb : r.rgba;
    return std::nullopt;
}

/// The component type we keep a file's pixels in: 8, 16 bits and half as they are, the rest
/// (32-bit integers, doubles, ...) as float.
fb::ComponentType kept_component(OIIO::TypeDesc t) {
    if (t == OIIO::TypeDesc::UINT8) return fb::ComponentType::kU8;
    if (t == OIIO::TypeDesc::UINT16) return fb::ComponentType::kU16;
    if (t == OIIO::TypeDesc::HALF) return fb::ComponentType::kHalf;
    return fb::ComponentType::kFloat;
}

/// Pixels of `channels` components of `bytes` each (grey, grey + alpha, RGB, RGBA) as an
/// image of `type` (RGB or RGBA): grey is copied to R, G and B.
fb::TypedImage widened(std::vector<std::uint8_t> raw, int width, int height, int channels,
                       int bytes, DataTypeId type) {
    fb::TypedImage out;
    if (channels >= 3) {
        out.type = type;
        out.width = width;
        out.height = height;
        out.bytes = std::move(raw);
        return out;
    }
    out.allocate(type, width, height);
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    const std::size_t in_step = static_cast<std::size_t>(channels) * bytes;
    const std::size_t out_step = static_cast<std::size_t>(out.components()) * bytes;
    for (std::size_t i = 0; i < pixels; ++i) {
        const std::uint8_t* from = &raw[i * in_step];
        std::uint8_t* to = &out.bytes[i * out_step];
        for (int c = 0; c < 3; ++c)
            std::memcpy(to + c * bytes, from, static_cast<std::size_t>(bytes));
        if (channels == 2)
            std::memcpy(to + 3 * bytes, from + bytes, static_cast<std::size_t>(bytes));
    }
    return out;
}

/// RGBE bytes of a pixel OIIO decoded. OIIO 2.4 decodes m·2^(E−136) (no half step, as
/// Walter's rgbe.c) with float rounding error, so: the exponent from the largest component
/// nudged up by 2^-16, then each mantissa rounded to nearest. Exact for every normalised pixel.
void rgbe_of_decoded(const float rgb[3], std::uint8_t out[4]) {
    float v = 0.0f;
    for (int i = 0; i < 3; ++i)
        v = std::max(v, rgb[i] > 0.0f ? rgb[i] : 0.0f);
    int e = 0;
    std::frexp(static_cast<double>(v) * (1.0 + 1.0 / 65536), &e);
    if (!(v > 0.0f) || e + 128 < 1) {
        out[0] = out[1] = out[2] = out[3] = 0;
        return;
    }
    e = std::min(e, 127);
    const double scale = std::ldexp(1.0, 8 - e);
    for (int i = 0; i < 3; ++i) {
        const double m = std::floor(std::max(0.0, static_cast<double>(rgb[i])) * scale + 0.5);
        out[i] = static_cast<std::uint8_t>(std::min(m, 255.0));
    }
    out[3] = static_cast<std::uint8_t>(e + 128);
}

/// Radiance floats (3 a pixel) as RGBE bytes.
fb::TypedImage rgbe_of(const std::vector<std::uint8_t>& raw, int width, int height) {
    fb::TypedImage out;
    out.allocate(DataTypeId::kRgbe, width, height);
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    for (std::size_t i = 0; i < pixels; ++i) {
        float rgb[3];
        std::memcpy(rgb, &raw[12 * i], sizeof rgb);
        rgbe_of_decoded(rgb, &out.bytes[4 * i]);
    }
    return out;
}

/// The zlib level of a png statement's `quality`: 1 to 100 map evenly onto levels 0 (stored)
/// to 9 (smallest), rounded; without one, level 3, which writes in about 40% of the time of
/// libpng's default 6 for a file about 15% larger (fbbench --compress).
int png_level(std::optional<int> quality) {
    constexpr int kDefaultPngLevel = 3;
    if (!quality) return kDefaultPngLevel;
    return std::clamp((9 * (*quality - 1) + 49) / 99, 0, 9);
}

bool write_oiio(OiioFormat f, const fb::TypedImage& image, const WriteOptions& options,
                ByteSink& sink) {
    const OiioDesc& d = desc(f);
    if (image.width < 1 || image.height < 1) {
        sink.fail("cannot write an empty image");
        return false;
    }
    switch (f) {
        case OiioFormat::kTif:
        case OiioFormat::kTifu:
            return write_tiff(d, image, options, sink);
        case OiioFormat::kHdr:
            return write_hdr(d, image, sink);
        default:
            break;
    }
    OIIO::ImageSpec spec = base_spec(image, oiio::type_of(image.component()), options);
    if (f == OiioFormat::kJpg) {
        std::string compression = "jpeg:";
        compression += std::to_string(options.quality.value_or(kDefaultJpegQuality));
        spec.attribute("Compression", compression);
        spec.attribute("jpeg:subsampling", "4:4:4");
    }
    if (f == OiioFormat::kPpm) spec.attribute("pnm:binary", 1);
    // PNG stores straight alpha; the executor already un-premultiplied (AlphaStore). RGBE bytes
    // go as they are (colour type 6, the exponent in the alpha sample).
    if (f == OiioFormat::kPng) {
        spec.attribute("oiio:UnassociatedAlpha", 1);
        spec.attribute("png:compressionLevel", png_level(options.quality));
    }
    return oiio::write_memory(
        d.plugin, spec, [&](OIIO::ImageOutput& out) { return oiio::write_rows(out, image); }, sink);
}

}  // namespace

std::optional<fb::TypedImage> read_oiio(OiioFormat f, std::span<const std::uint8_t> bytes,
                                        const std::string& path, std::string& error) {
    std::unique_ptr<OIIO::Filesystem::IOMemReader> proxy;
    std::unique_ptr<OIIO::ImageInput> in =
        oiio::open_memory(desc(f).plugin, bytes, path, proxy, error);
    if (!in) return std::nullopt;
    const OIIO::ImageSpec& spec = in->spec();
    // Channels beyond the fourth (extra mattes) are not read. A 32-bit BMP with the version 3
    // header (BITMAPINFOHEADER) has no alpha: its fourth byte is reserved (alpha masks come
    // with the version 4 header), whatever it holds; OpenImageIO 2.4 reads it as alpha.
    int channels = std::min(spec.nchannels, 4);
    if (f == OiioFormat::kBmp && channels == 4 && spec.get_int_attribute("bmp:version", 0) < 4)
        channels = 3;
    const fb::ComponentType kept =
        f == OiioFormat::kHdr ? fb::ComponentType::kFloat : kept_component(spec.format);
    const int size = fb::component_bytes(kept);
    const std::optional<std::size_t> n =
        checked_image_size(spec.width, spec.height, static_cast<std::size_t>(channels) * size);
    if (spec.width < 1 || spec.height < 1 || channels < 1 || !n) {
        error = oiio::read_error(path, "unsupported image size or channel count");
        return std::nullopt;
    }
    std::vector<std::uint8_t> raw(*n);
    if (!oiio::read_rows(*in, 0, channels, oiio::type_of(kept), spec.width, spec.height,
                         raw.data())) {
        error = oiio::read_error(path, in->geterror());
        return std::nullopt;
    }
    if (f == OiioFormat::kHdr) return rgbe_of(raw, spec.width, spec.height);
    return widened(std::move(raw), spec.width, spec.height, channels, size,
                   *colour_type(channels, kept));
}

std::optional<FileLayout> tiff_layout(std::span<const std::uint8_t> bytes) {
    if (!sniff_oiio(OiioFormat::kTif, bytes)) return std::nullopt;
    const std::optional<OIIO::ImageSpec> spec =
        oiio::read_spec(desc(OiioFormat::kTif).plugin, bytes);
    if (!spec) return std::nullopt;
    // TIFF 6.0 Orientation: 1 top-left, 2 top-right, 3 bottom-right, 4 bottom-left; 5-8 store
    // columns, not rows.
    const int orientation = spec->get_int_attribute("Orientation", 1);
    if (orientation < 1 || orientation > 4) return std::nullopt;
    std::string compression = spec->get_string_attribute("compression", "none");
    if (compression == "none") compression = "--";
    return FileLayout{orientation <= 2 ? LineOrder::kTopDown : LineOrder::kBottomUp, compression};
}

void add_oiio_entries(OiioModule& m) {
    m.write = write_oiio;
    m.read = read_oiio;
    m.tiff_layout = tiff_layout;
}

}  // namespace fbtrace::output
