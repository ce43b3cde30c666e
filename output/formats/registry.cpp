// The format registry: one table names every file format fbtrace writes (DESIGN.md). A new
// format adds its own source file, one line here, its test and its goldens.
#include <algorithm>
#include <cctype>
#include <climits>
#include <filesystem>

#include "output/formats/alias_pix.h"
#include "output/formats/catia_picture.h"
#include "output/formats/format.h"
#include "output/formats/maya_iff.h"
#include "output/formats/mi_image.h"
#include "output/formats/null_format.h"
#include "output/formats/quantel.h"
#include "output/formats/rla.h"
#include "output/formats/sgi.h"
#include "output/formats/softimage_pic.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;
using M = MiFormat;

/// `null` accepts every type; rgba, the first, is its default.
std::vector<T> every_type() {
    std::vector<T> all;
    for (const fb::DataTypeDesc& d : fb::data_types())
        all.push_back(d.id);
    return all;
}

// Keywords, types (default first), compression and descriptions as in the seed's table; the
// seed's per-type lines of one format are joined, with the magic numbers in parentheses. Only
// formats that are implemented are listed.
const std::vector<FormatDesc>& table() {
    static const std::vector<FormatDesc> kFormats = {
        {"rla",
         {"rla"},
         {T::kRgba, T::kRgba16},
         "RLE",
         "8-bit or 16-bit Utah/Wavefront color, type A",
         kRlaMaxDimension,
         write_rla,
         read_rla,
         sniff_rla},
        {"rlb",
         {"rlb"},
         {T::kRgba},
         "RLE",
         "Utah/Wavefront color, type B",
         kRlaMaxDimension,
         write_rlb,
         read_rla,
         sniff_rlb},
        {"pic",
         {"pic"},
         {T::kRgba},
         "RLE",
         "Softimage color",
         kPicMaxDimension,
         write_pic,
         read_pic,
         sniff_pic},
        // Headerless: read with the size of the .pic of the same name beside it.
        {"Zpic",
         {"zpic"},
         {T::kZ},
         "--",
         "Softimage depth map (read with the .pic beside it)",
         kPicMaxDimension,
         write_zpic,
         read_zpic,
         sniff_zpic},
        {"alias",
         {"pix", "als"},
         {T::kRgb},
         "RLE",
         "Alias color",
         kAliasMaxDimension,
         write_alias_pix,
         read_alias_pix,
         sniff_alias_pix},
        {"rgb",
         {"rgb", "rgba", "sgi", "bw"},
         {T::kRgba, T::kRgb, T::kRgba16, T::kRgb16},
         "RLE",
         "Silicon Graphics 8-bit or 16-bit RGBA or RGB color",
         kSgiMaxDimension,
         write_sgi,
         read_sgi,
         sniff_sgi},
        {"iff",
         {"iff"},
         {T::kRgb, T::kRgba, T::kRgb16, T::kRgba16},
         "RLE",
         "Alias|Wavefront Maya 8-bit or 16-bit RGB or RGBA image",
         kIffMaxDimension,
         write_maya_iff,
         read_maya_iff,
         sniff_maya_iff},
        // No published layout: writing refuses with the reason (docs/formats-legacy.md).
        {"picture",
         {},
         {T::kRgb},
         "RLE",
         "Dassault Systemes CATIA PICTURE (refused: no published layout)",
         INT_MAX,
         write_catia_picture,
         nullptr,
         nullptr},
        // Headerless frames of one size; the reader tells PAL and NTSC apart by the file size.
        {"qntpal",
         {"qntpal", "yuv"},
         {T::kRgb},
         "YUV",
         "Abekas/Quantel, PAL (720x576)",
         kQuantelWidth,
         write_qntpal,
         read_quantel,
         sniff_quantel},
        {"qntntsc",
         {"qntntsc"},
         {T::kRgb},
         "YUV",
         "Abekas/Quantel, NTSC (720x486)",
         kQuantelWidth,
         write_qntntsc,
         read_quantel,
         sniff_quantel},
        {"ct",
         {"ct"},
         {T::kRgba, T::kRgba16, T::kRgbaFp},
         "--",
         "mental images 8-bit, 16-bit or floating-point color (3, 6, 11)",
         kMiMaxDimension,
         write_mi_image<M::kCt>,
         read_mi_image<M::kCt>,
         sniff_mi_image<M::kCt>},
        {"st",
         {"st"},
         {T::kA, T::kA16, T::kAFp, T::kCoverage},
         "--",
         "mental images 8-bit, 16-bit or floating-point alpha, coverage (4, 7, 15)",
         kMiMaxDimension,
         write_mi_image<M::kSt>,
         read_mi_image<M::kSt>,
         sniff_mi_image<M::kSt>},
        {"vt",
         {"vt"},
         {T::kVta},
         "--",
         "mental images alpha basis vectors (5)",
         kMiMaxDimension,
         write_mi_image<M::kVt>,
         read_mi_image<M::kVt>,
         sniff_mi_image<M::kVt>},
        {"wt",
         {"wt"},
         {T::kVts},
         "--",
         "mental images intensity basis vectors (16)",
         kMiMaxDimension,
         write_mi_image<M::kWt>,
         read_mi_image<M::kWt>,
         sniff_mi_image<M::kWt>},
        {"zt",
         {"zt"},
         {T::kZ},
         "--",
         "mental images depth map (8)",
         kMiMaxDimension,
         write_mi_image<M::kZt>,
         read_mi_image<M::kZt>,
         sniff_mi_image<M::kZt>},
        {"nt",
         {"nt"},
         {T::kN},
         "--",
         "mental images normal-vector map (9)",
         kMiMaxDimension,
         write_mi_image<M::kNt>,
         read_mi_image<M::kNt>,
         sniff_mi_image<M::kNt>},
        {"mt",
         {"mt"},
         {T::kM},
         "--",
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
         "mental images label map (10)",
         kMiMaxDimension,
         write_mi_image<M::kTt>,
         read_mi_image<M::kTt>,
         sniff_mi_image<M::kTt>},
        {"bit",
         {"bit"},
         {T::kBit},
         "--",
         "mental images mask bitmap (13)",
         kMiMaxDimension,
         write_mi_image<M::kBit>,
         read_mi_image<M::kBit>,
         sniff_mi_image<M::kBit>},
        {"ht",
         {"ht"},
         {T::kRgbe},
         "--",
         "mental images high dynamic range color, RGBE (14)",
         kMiMaxDimension,
         write_mi_image<M::kHt>,
         read_mi_image<M::kHt>,
         sniff_mi_image<M::kHt>},
        {"null",
         {},
         every_type(),
         "--",
         "null, deleted on close, write only",
         INT_MAX,
         write_null,
         nullptr,
         nullptr},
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

/// "rgba#, rgba_16, rgba_fp" (the default marked, as the seed does), or "any".
std::string types_column(const FormatDesc& f) {
    if (f.types.size() == static_cast<std::size_t>(fb::kDataTypeCount)) return "any";
    std::string s;
    for (std::size_t i = 0; i < f.types.size(); ++i) {
        if (i > 0) s += ", ";
        s += fb::data_type(f.types[i]).name;
        if (i == 0) s += '#';
    }
    return s;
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
    return std::find(f.types.begin(), f.types.end(), t) != f.types.end();
}

std::string accepted_list(const FormatDesc& f) {
    std::string s;
    for (fb::DataTypeId t : f.types) {
        if (!s.empty()) s += ", ";
        s += fb::data_type(t).name;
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

std::string format_table() {
    std::size_t type_width = 5;
    for (const FormatDesc& f : table())
        type_width = std::max(type_width, types_column(f).size());
    const auto line = [&](std::string_view fmt, const std::string& types, std::string_view compress,
                          std::string_view description) {
        std::string s(fmt);
        pad_to(s, 8);
        s += types;
        pad_to(s, 8 + type_width + 2);
        s += compress;
        pad_to(s, 8 + type_width + 2 + 10);
        s += description;
        s += '\n';
        return s;
    };
    std::string out = line("format", "types", "compress", "description");
    for (const FormatDesc& f : table())
        out += line(f.keyword, types_column(f), f.compression, f.description);
    out += "# marks the default type\n";
    return out;
}

}  // namespace fbtrace::output
