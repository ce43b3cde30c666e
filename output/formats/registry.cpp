// The format registry: one table names every file format fbtrace writes (DESIGN.md). A new
// format adds its own source file, one line here, its test and its goldens.
#include <algorithm>
#include <array>
#include <cctype>
#include <climits>
#include <filesystem>

#include "output/formats/alias_pix.h"
#include "output/formats/bmp.h"
#include "output/formats/catia_picture.h"
#include "output/formats/exr.h"
#include "output/formats/format.h"
#include "output/formats/map_image.h"
#include "output/formats/maya_iff.h"
#include "output/formats/mi_image.h"
#include "output/formats/null_format.h"
#include "output/formats/oiio_formats.h"
#include "output/formats/quantel.h"
#include "output/formats/rla.h"
#include "output/formats/sgi.h"
#include "output/formats/softimage_pic.h"
#include "output/formats/tga.h"
#include "output/message.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;
using M = MiFormat;
using O = OiioFormat;
using L = LineOrder;

/// `null` accepts every type; rgba, the first, is its default. Synonyms (s for a) are not
/// listed: accepts() takes them wherever the type they stand for is.
std::vector<T> every_type() {
    std::vector<T> all;
    for (const fb::DataTypeDesc& d : fb::data_types())
        if (fb::canonical_type(d.id) == d.id) all.push_back(d.id);
    return all;
}

// Keywords, types (default first), compression and descriptions as in the seed's table; the
// seed's per-type lines of one format are joined, with the magic numbers in parentheses. Only
// formats that are implemented are listed; exr and png, beyond the seed, come last. rgbe is
// accepted by every format that accepts 8-bit rgba (seed: "mental ray will also allow storing
// RGBE data in any 8-bit RGBA format, such as SGI RGB"), its four bytes stored as R, G, B, A.
// s, s_16 and s_fp are not listed: accepts() takes them wherever a, a_16, a_fp are.
// Line orders as each format's source file (and FORMATS.md, SPEC.md §5) states them for the
// files we write; tif, tga, bmp and exr files may say otherwise in their headers (layout).
const std::vector<FormatDesc>& table() {
    static const std::vector<FormatDesc> kFormats = {
        {"rla",
         {"rla"},
         {T::kRgba, T::kRgba16, T::kRgbaFp, T::kRgb, T::kRgb16, T::kRgbFp, T::kRgbe},
         "RLE",
         L::kBottomUp,
         "8-bit, 16-bit or floating-point Utah/Wavefront color, type A",
         kRlaMaxDimension,
         write_rla,
         read_rla,
         sniff_rla},
        {"rlb",
         {"rlb"},
         {T::kRgba, T::kRgbe},
         "RLE",
         L::kBottomUp,
         "Utah/Wavefront color, type B",
         kRlaMaxDimension,
         write_rlb,
         read_rla,
         sniff_rlb},
        {"pic",
         {"pic"},
         {T::kRgba, T::kRgba16, T::kRgb, T::kRgb16, T::kRgbe},
         "RLE",
         L::kTopDown,
         "8-bit or 16-bit Softimage color",
         kPicMaxDimension,
         write_pic,
         read_pic,
         sniff_pic},
        // Headerless: read with the size of the .pic of the same name beside it.
        {"Zpic",
         {"zpic"},
         {T::kZ},
         "--",
         L::kTopDown,
         "Softimage depth map (read with the .pic beside it)",
         kPicMaxDimension,
         write_zpic,
         read_zpic,
         sniff_zpic},
        {"alias",
         {"pix", "als"},
         {T::kRgb},
         "RLE",
         L::kTopDown,
         "Alias color",
         kAliasMaxDimension,
         write_alias_pix,
         read_alias_pix,
         sniff_alias_pix},
        {"rgb",
         {"rgb", "rgba", "sgi", "bw"},
         {T::kRgba, T::kRgb, T::kRgba16, T::kRgb16, T::kRgbe},
         "RLE",
         L::kBottomUp,
         "Silicon Graphics 8-bit or 16-bit RGBA or RGB color",
         kSgiMaxDimension,
         write_sgi,
         read_sgi,
         sniff_sgi},
        {.keyword = "jpg",
         .extensions = {"jpg", "jpeg"},
         .types = {T::kRgb},
         .compression = "JPEG",
         .line_order = L::kTopDown,
         .description = "JFIF picture (quality 1-100, default 90)",
         .max_dimension = kJpegMaxDimension,
         .write = write_oiio_image<O::kJpg>,
         .read = read_oiio_image<O::kJpg>,
         .sniff = sniff_oiio_image<O::kJpg>,
         .takes_quality = true,
         .library_bytes = true,
         .takes_dpi = true},
        {.keyword = "tif",
         .extensions = {"tif", "tiff"},
         .types = {T::kRgba, T::kRgba16, T::kRgb, T::kRgb16, T::kRgbe},
         .compression = "RLE",
         .line_order = L::kTopDown,
         .description = "8-bit or 16-bit RGBA or RGB TIFF, PackBits",
         .max_dimension = INT_MAX,
         .write = write_oiio_image<O::kTif>,
         .read = read_oiio_image<O::kTif>,
         .sniff = sniff_oiio_image<O::kTif>,
         .layout = tiff_layout,
         .library_bytes = true,
         .takes_dpi = true},
        {.keyword = "tifu",
         .extensions = {},
         .types = {T::kRgba, T::kRgba16, T::kRgbaFp, T::kRgb, T::kRgb16, T::kRgbFp, T::kRgbe},
         .compression = "--",
         .line_order = L::kTopDown,
         .description = "8-bit, 16-bit or floating-point RGBA or RGB TIFF, uncompressed",
         .max_dimension = INT_MAX,
         .write = write_oiio_image<O::kTifu>,
         .read = read_oiio_image<O::kTif>,  // one TIFF reader for both
         .sniff = sniff_oiio_image<O::kTif>,
         .layout = tiff_layout,
         .library_bytes = true,
         .takes_dpi = true},
        // Several types: the colour and, beside it, its depth as a ZBUF chunk ("+rgba,z").
        {.keyword = "iff",
         .extensions = {"iff"},
         .types = {T::kRgb, T::kRgba, T::kRgb16, T::kRgba16, T::kRgbe},
         .compression = "RLE",
         .line_order = L::kBottomUp,
         .description = "Alias|Wavefront Maya 8-bit or 16-bit RGB or RGBA image, depth beside",
         .max_dimension = kIffMaxDimension,
         .write = write_maya_iff,
         .read = read_maya_iff,
         .sniff = sniff_maya_iff,
         .multi_type = true,
         .write_layers = write_maya_iff_layers,
         .channel_names = maya_iff_channel_names,
         .read_layers = read_maya_iff_layers,
         .beside_types = {T::kZ}},
        // No published layout: writing refuses with the reason (docs/formats-legacy.md).
        {.keyword = "picture",
         .extensions = {},
         .types = {T::kRgb},
         .compression = "RLE",
         .line_order = L::kNone,
         .description = "Dassault Systemes CATIA PICTURE (refused: no published layout)",
         .max_dimension = INT_MAX,
         .write = write_catia_picture,
         .read = nullptr,
         .sniff = nullptr,
         .fits = catia_picture_fits},
        {.keyword = "hdr",
         .extensions = {"hdr", "rgbe"},
         .types = {T::kRgbe},
         .compression = "RLE",
         .line_order = L::kTopDown,
         .description = "Radiance high dynamic range color",
         .max_dimension = INT_MAX,
         .write = write_oiio_image<O::kHdr>,
         .read = read_oiio_image<O::kHdr>,
         .sniff = sniff_oiio_image<O::kHdr>,
         .library_bytes = true},
        {.keyword = "ppm",
         .extensions = {"ppm", "pnm"},
         .types = {T::kRgb},
         .compression = "--",
         .line_order = L::kTopDown,
         .description = "Portable pixmap, 8-bit P6 binary",
         .max_dimension = INT_MAX,
         .write = write_oiio_image<O::kPpm>,
         .read = read_oiio_image<O::kPpm>,
         .sniff = sniff_oiio_image<O::kPpm>,
         .library_bytes = true},
        {.keyword = "tga",
         .extensions = {"tga"},
         .types = {T::kRgba, T::kRgbe, T::kRgb},
         .compression = "--",
         .line_order = L::kBottomUp,
         .description = "Targa color, 32-bit (24-bit rgb) uncompressed",
         .max_dimension = kTgaMaxDimension,
         .write = write_tga,
         .read = read_oiio_image<O::kTga>,
         .sniff = nullptr,
         .fits = tga_fits,
         .layout = tga_layout},
        {.keyword = "bmp",
         .extensions = {"bmp"},
         .types = {T::kRgb},
         .compression = "RLE",
         .line_order = L::kBottomUp,
         .description = "MS Windows color: RLE8 and a palette if <= 256 colors, else 24-bit",
         .max_dimension = INT_MAX,
         .write = write_bmp,
         .read = read_oiio_image<O::kBmp>,
         .sniff = sniff_oiio_image<O::kBmp>,
         .fits = bmp_fits,
         .layout = bmp_layout,
         .takes_dpi = true},
        // Headerless frames of one size; the reader tells PAL and NTSC apart by the file size.
        {.keyword = "qntpal",
         .extensions = {"qntpal", "yuv"},
         .types = {T::kRgb},
         .compression = "YUV",
         .line_order = L::kTopDown,
         .description = "Abekas/Quantel, PAL (720x576)",
         .max_dimension = kQuantelWidth,
         .write = write_qntpal,
         .read = read_quantel,
         .sniff = sniff_quantel,
         .fits = qntpal_fits,
         .frame_size = {kQuantelWidth, kQuantelPalHeight}},
        {.keyword = "qntntsc",
         .extensions = {"qntntsc"},
         .types = {T::kRgb},
         .compression = "YUV",
         .line_order = L::kTopDown,
         .description = "Abekas/Quantel, NTSC (720x486)",
         .max_dimension = kQuantelWidth,
         .write = write_qntntsc,
         .read = read_quantel,
         .sniff = sniff_quantel,
         .fits = qntntsc_fits,
         .frame_size = {kQuantelWidth, kQuantelNtscHeight}},
        {"ct",
         {"ct"},
         {T::kRgba, T::kRgba16, T::kRgbaFp, T::kRgbe},
         "--",
         L::kBottomUp,
         "mental images 8-bit, 16-bit or floating-point color (3, 6, 11)",
         kMiMaxDimension,
         write_mi_image<M::kCt>,
         read_mi_image<M::kCt>,
         sniff_mi_image<M::kCt>},
        {"st",
         {"st"},
         {T::kA, T::kA16, T::kAFp, T::kCoverage},
         "--",
         L::kBottomUp,
         "mental images 8-bit, 16-bit or floating-point alpha, coverage (4, 7, 15)",
         kMiMaxDimension,
         write_mi_image<M::kSt>,
         read_mi_image<M::kSt>,
         sniff_mi_image<M::kSt>},
        {"vt",
         {"vt"},
         {T::kVta},
         "--",
         L::kBottomUp,
         "mental images alpha basis vectors (5)",
         kMiMaxDimension,
         write_mi_image<M::kVt>,
         read_mi_image<M::kVt>,
         sniff_mi_image<M::kVt>},
        {"wt",
         {"wt"},
         {T::kVts},
         "--",
         L::kBottomUp,
         "mental images intensity basis vectors (16)",
         kMiMaxDimension,
         write_mi_image<M::kWt>,
         read_mi_image<M::kWt>,
         sniff_mi_image<M::kWt>},
        {"zt",
         {"zt"},
         {T::kZ},
         "--",
         L::kBottomUp,
         "mental images depth map (8)",
         kMiMaxDimension,
         write_mi_image<M::kZt>,
         read_mi_image<M::kZt>,
         sniff_mi_image<M::kZt>},
        {"nt",
         {"nt"},
         {T::kN},
         "--",
         L::kBottomUp,
         "mental images normal-vector map (9)",
         kMiMaxDimension,
         write_mi_image<M::kNt>,
         read_mi_image<M::kNt>,
         sniff_mi_image<M::kNt>},
        {"mt",
         {"mt"},
         {T::kM},
         "--",
         L::kBottomUp,
         "mental images motion-vector map (12)",
         kMiMaxDimension,
         write_mi_image<M::kMt>,
         read_mi_image<M::kMt>,
         sniff_mi_image<M::kMt>},
        // The seed calls tt a "normal-vector map", a slip: it holds labels.
        {"tt",
         {"tt"},
         {T::kTag},
         "--",
         L::kBottomUp,
         "mental images label map (10)",
         kMiMaxDimension,
         write_mi_image<M::kTt>,
         read_mi_image<M::kTt>,
         sniff_mi_image<M::kTt>},
        {"bit",
         {"bit"},
         {T::kBit},
         "--",
         L::kBottomUp,
         "mental images mask bitmap (13)",
         kMiMaxDimension,
         write_mi_image<M::kBit>,
         read_mi_image<M::kBit>,
         sniff_mi_image<M::kBit>},
        {"ht",
         {"ht"},
         {T::kRgbe},
         "--",
         L::kBottomUp,
         "mental images high dynamic range color, RGBE (14)",
         kMiMaxDimension,
         write_mi_image<M::kHt>,
         read_mi_image<M::kHt>,
         sniff_mi_image<M::kHt>},
        {.keyword = "map",
         .extensions = {"map"},
         .types = every_type(),
         .compression = "--",
         .line_order = L::kBottomUp,
         .description = "mental images memory map (host byte order, optional pyramid)",
         .max_dimension = kMapMaxDimension,
         .write = write_map,
         .read = read_map,
         .sniff = sniff_map},
        {.keyword = "null",
         .extensions = {},
         .types = every_type(),
         .compression = "--",
         .line_order = L::kNone,
         .description = "null, deleted on close, write only",
         .max_dimension = INT_MAX,
         .write = write_null,
         .read = nullptr,
         .sniff = nullptr,
         .lasting = false},
        {.keyword = "exr",
         .extensions = {"exr"},
         .types = {T::kRgbaH, T::kRgbaFp, T::kRgba, T::kRgba16, T::kRgbH, T::kRgbFp, T::kRgb,
                   T::kRgb16, T::kRgbe, T::kA, T::kA16, T::kAFp, T::kZ, T::kN, T::kM, T::kTag,
                   T::kCoverage},
         .compression = "ZIP",
         .line_order = L::kTopDown,
         .description = "OpenEXR, several buffers a file (beyond the seed)",
         .max_dimension = INT_MAX,
         .write = write_exr,
         .read = read_exr,
         .sniff = sniff_exr,
         .multi_type = true,
         .alpha = AlphaStore::kAssociated,
         .compress_modes = exr_compress_modes(),
         .write_layers = write_exr_layers,
         .channel_names = exr_channel_names,
         .read_layers = read_exr_layers,
         .layout = exr_layout,
         .library_bytes = true},
        {.keyword = "png",
         .extensions = {"png"},
         .types = {T::kRgb, T::kRgba, T::kRgb16, T::kRgba16, T::kRgbe},
         .compression = "Deflate",
         .line_order = L::kTopDown,
         .description = "PNG, 8-bit or 16-bit RGB or RGBA (beyond the seed)",
         .max_dimension = INT_MAX,
         .write = write_oiio_image<O::kPng>,
         .read = read_oiio_image<O::kPng>,
         .sniff = sniff_oiio_image<O::kPng>,
         .alpha = AlphaStore::kUnassociated,
         .library_bytes = true,
         .takes_dpi = true},
    };
    return kFormats;
}

std::string lower(std::string s) {
    for (char& c : s)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool has_extension(const FormatDesc& f, const std::string& ext) {
    return std::find(f.extensions.begin(), f.extensions.end(), ext) != f.extensions.end();
}

/// "z" (iff): the beside types, for messages.
std::string beside_text(const FormatDesc& f) {
    std::string s;
    for (T t : f.beside_types) {
        s += s.empty() ? "" : ", ";
        s += fb::data_type(t).name;
    }
    return s;
}

/// "rgba#, rgba_16, rgba_fp" (the default marked, as the seed does), or "any"; beside types
/// follow with a plus: "rgb#, rgba, +z".
std::string types_column(const FormatDesc& f) {
    if (f.types == every_type()) return "any";
    std::string s;
    for (std::size_t i = 0; i < f.types.size(); ++i) {
        if (i > 0) s += ", ";
        s += fb::data_type(f.types[i]).name;
        if (i == 0) s += '#';
    }
    for (T t : f.beside_types) {
        s += ", +";
        s += fb::data_type(t).name;
    }
    return s;
}

/// A types column split after commas into lines of at most 34 characters.
std::vector<std::string> wrapped(const std::string& column) {
    constexpr std::size_t kWidth = 34;
    std::vector<std::string> lines(1);
    std::size_t at = 0;
    while (at < column.size()) {
        std::size_t end = column.find(", ", at);
        end = end == std::string::npos ? column.size() : end + 1;  // keep the comma
        const std::string word = column.substr(at, end - at);
        if (!lines.back().empty() && lines.back().size() + 1 + word.size() > kWidth)
            lines.emplace_back();
        if (!lines.back().empty()) lines.back() += ' ';
        lines.back() += word;
        at = end < column.size() ? end + 1 : end;
    }
    return lines;
}

void pad_to(std::string& line, std::size_t width) {
    line.append(width > line.size() ? width - line.size() : 0, ' ');
}

}  // namespace

std::span<const FormatDesc> formats() {
    return table();
}

const FormatDesc* find_format(std::string_view keyword) {
    for (const FormatDesc& f : table())
        if (f.keyword == keyword) return &f;
    return nullptr;
}

fb::DataTypeId default_type(const FormatDesc& f) {
    return f.types.front();
}

bool accepts(const FormatDesc& f, fb::DataTypeId t) {
    return std::find(f.types.begin(), f.types.end(), fb::canonical_type(t)) != f.types.end();
}

bool holds_beside(const FormatDesc& f, fb::DataTypeId t) {
    return std::find(f.beside_types.begin(), f.beside_types.end(), fb::canonical_type(t)) !=
           f.beside_types.end();
}

std::string accepted_list(const FormatDesc& f) {
    std::string s;
    for (fb::DataTypeId t : f.types) {
        if (!s.empty()) s += ", ";
        s += fb::data_type(t).name;
    }
    if (!f.beside_types.empty()) s += "; " + beside_text(f) + " beside one of them";
    return s;
}

std::string multi_type_formats() {
    std::string s;
    for (const FormatDesc& f : table()) {
        if (!f.multi_type) continue;
        if (!s.empty()) s += ", ";
        s += f.keyword;
    }
    return s;
}

const FormatDesc* detect_format(std::span<const std::uint8_t> head, const std::string& path) {
    std::string ext = lower(std::filesystem::path(path).extension().string());
    if (!ext.empty()) ext.erase(0, 1);
    // Content first; where several formats recognise it, the one the extension names.
    const FormatDesc* by_content = nullptr;
    for (const FormatDesc& f : table()) {
        if (!f.read || !f.sniff || !f.sniff(head)) continue;
        if (has_extension(f, ext)) return &f;
        if (!by_content) by_content = &f;
    }
    if (by_content) return by_content;
    for (const FormatDesc& f : table())
        if (f.read && has_extension(f, ext)) return &f;
    return nullptr;
}

std::string_view line_order_name(LineOrder order) {
    static constexpr std::array<std::string_view, 4> kNames = {"unstated", "bottom-to-top",
                                                               "top-to-bottom", "none"};
    return kNames[static_cast<std::size_t>(order)];
}

FileLayout file_layout(const FormatDesc& f, std::span<const std::uint8_t> bytes) {
    if (f.layout)
        if (std::optional<FileLayout> stated = f.layout(bytes)) return *stated;
    return {f.line_order, std::string(f.compression)};
}

bool fits_size(const FormatDesc& f, int width, int height, fb::DataTypeId type, std::string& why) {
    if (width > f.max_dimension || height > f.max_dimension) {
        why = in_quotes(f.keyword);
        why += " cannot hold a " + std::to_string(width);
        why += 'x';
        why += std::to_string(height);
        why += " image (at most " + std::to_string(f.max_dimension);
        why += " pixels a side)";
        return false;
    }
    return !f.fits || f.fits(width, height, type, why);
}

std::string format_table() {
    std::vector<std::vector<std::string>> types;
    std::size_t type_width = 5;
    for (const FormatDesc& f : table()) {
        types.push_back(wrapped(types_column(f)));
        for (const std::string& l : types.back())
            type_width = std::max(type_width, l.size());
    }
    const auto line = [&](std::string_view fmt, const std::string& type_text,
                          std::string_view compress, std::string_view description) {
        std::string s(fmt);
        pad_to(s, 8);
        s += type_text;
        if (compress.empty() && description.empty()) return s + '\n';
        pad_to(s, 8 + type_width + 2);
        s += compress;
        pad_to(s, 8 + type_width + 2 + 10);
        s += description;
        s += '\n';
        return s;
    };
    std::string out = line("format", "types", "compress", "description");
    for (std::size_t i = 0; i < table().size(); ++i) {
        const FormatDesc& f = table()[i];
        out += line(f.keyword, types[i].front(), f.compression, f.description);
        for (std::size_t k = 1; k < types[i].size(); ++k)
            out += line("", types[i][k], "", "");
    }
    out += "# marks the default type; +z: only beside another type in one file (\"rgba,z\")\n";
    out += "s, s_16, s_fp: accepted wherever a, a_16, a_fp are (the seed's synonyms)\n";
    return out;
}

}  // namespace fbtrace::output
