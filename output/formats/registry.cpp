// The format registry: the list of rows (formats.def), look-ups, detection, the checks every
// write passes, and the table `fbtrace --list-formats` prints. Each row lives in its format's
// own source file; a new format adds its files and one line to formats.def.
#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>

#include "output/formats/format.h"
#include "output/message.h"

namespace fbtrace::output {

#define FB_FORMAT(name) const FormatDesc& name##_format();
#include "output/formats/formats.def"
#undef FB_FORMAT

namespace {

// Copies of the rows, in the list's order, so that formats() is one contiguous span.
const std::vector<FormatDesc>& table() {
    static const std::vector<FormatDesc> kFormats = {
#define FB_FORMAT(name) name##_format(),
#include "output/formats/formats.def"
#undef FB_FORMAT
    };
    return kFormats;
}

/// Fails `sink` with "format "kw" cannot hold type "t" (accepted: ...)" and returns false.
bool refuse_type(std::string_view keyword, fb::DataTypeId type, std::string_view accepted,
                 ByteSink& sink) {
    sink.fail("format " + in_quotes(keyword) + " cannot hold type " +
              in_quotes(fb::data_type(type).name) + " (accepted: " + std::string(accepted) + ")");
    return false;
}

/// "rgba, rgba_16, rgba_fp": `types` by name, for messages.
std::string type_names(const std::vector<fb::DataTypeId>& types) {
    std::string s;
    for (fb::DataTypeId t : types) {
        if (!s.empty()) s += ", ";
        s += fb::data_type(t).name;
    }
    return s;
}

std::string lower(std::string s) {
    for (char& c : s)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

/// "rla" for "shots/a.RLA": the extension without its dot, in lower case ("" if none).
std::string extension_of(const std::string& path) {
    std::string ext = lower(std::filesystem::path(path).extension().string());
    if (!ext.empty()) ext.erase(0, 1);
    return ext;
}

bool has_extension(const FormatDesc& f, const std::string& ext) {
    return std::find(f.extensions.begin(), f.extensions.end(), ext) != f.extensions.end();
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
    for (fb::DataTypeId t : f.beside_types) {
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

/// The oiio column: "yes", "read" or "--".
std::string_view oiio_column(OiioUse use) {
    static constexpr std::array<std::string_view, 3> kNames = {"--", "read", "yes"};
    return kNames[static_cast<std::size_t>(use)];
}

void pad_to(std::string& line, std::size_t width) {
    line.append(width > line.size() ? width - line.size() : 0, ' ');
}

}  // namespace

OiioUse oiio_use(const FormatDesc& f) {
    if (f.library_bytes) return OiioUse::kAll;
    return f.library_reads ? OiioUse::kReads : OiioUse::kNone;
}

bool FormatDesc::write(const fb::TypedImage& image, const WriteOptions& options,
                       ByteSink& sink) const {
    if (!accepts(*this, image.type))
        return refuse_type(keyword, image.type, type_names(types), sink);
    return encode(image, options, sink);
}

bool FormatDesc::write_layers(std::span<const Layer> layers, const WriteOptions& options,
                              ByteSink& sink) const {
    if (!encode_layers) {
        sink.fail("internal error: format " + in_quotes(keyword) + " holds one image a file");
        return false;
    }
    for (const Layer& layer : layers)
        if (!accepts(*this, layer.image->type) && !holds_beside(*this, layer.image->type))
            return refuse_type(keyword, layer.image->type, accepted_list(*this), sink);
    return encode_layers(layers, options, sink);
}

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
    std::string s = type_names(f.types);
    if (!f.beside_types.empty()) s += "; " + type_names(f.beside_types) + " beside one of them";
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

std::vector<fb::DataTypeId> every_type() {
    std::vector<fb::DataTypeId> all;
    for (const fb::DataTypeDesc& d : fb::data_types())
        if (fb::canonical_type(d.id) == d.id && d.components > 0)  // not fbtrace's own
            all.push_back(d.id);
    return all;
}

const FormatDesc* find_format_by_extension(const std::string& path) {
    const std::string ext = extension_of(path);
    for (const FormatDesc& f : table())
        if (has_extension(f, ext)) return &f;
    return nullptr;
}

const FormatDesc* detect_format(std::span<const std::uint8_t> head, const std::string& path) {
    const std::string ext = extension_of(path);
    // Content first; where several formats recognise it, the one the extension names.
    const FormatDesc* by_content = nullptr;
    for (const FormatDesc& f : table()) {
        if (!f.read || !f.sniff || !f.sniff(head)) continue;
        if (has_extension(f, ext)) return &f;
        if (!by_content) by_content = &f;
    }
    if (by_content) return by_content;
    const FormatDesc* by_extension = find_format_by_extension(path);
    return by_extension && by_extension->read ? by_extension : nullptr;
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
                          std::string_view compress, std::string_view oiio,
                          std::string_view description) {
        std::string s(fmt);
        pad_to(s, 8);
        s += type_text;
        if (compress.empty() && description.empty()) return s + '\n';
        pad_to(s, 8 + type_width + 2);
        s += compress;
        pad_to(s, 8 + type_width + 2 + 10);
        s += oiio;
        pad_to(s, 8 + type_width + 2 + 10 + 6);
        s += description;
        s += '\n';
        return s;
    };
    std::string out = line("format", "types", "compress", "oiio", "description");
    for (std::size_t i = 0; i < table().size(); ++i) {
        const FormatDesc& f = table()[i];
        out += line(f.keyword, types[i].front(), f.compression, oiio_column(oiio_use(f)),
                    f.description);
        for (std::size_t k = 1; k < types[i].size(); ++k)
            out += line("", types[i][k], "", "", "");
    }
    out += "# marks the default type; +z: only beside another type in one file (\"rgba,z\")\n";
    out += "oiio: OpenImageIO writes and reads the files (yes) or reads them (read), from\n";
    out += "libfbtrace_oiio.so, loaded only when such a file is written or read\n";
    out += "s, s_16, s_fp: accepted wherever a, a_16, a_fp are (the seed's synonyms)\n";
    return out;
}

}  // namespace fbtrace::output
