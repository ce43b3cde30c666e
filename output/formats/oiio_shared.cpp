// What the executables and libfbtrace_oiio.so both compile (see oiio_shared.h): signatures and
// EXR channel naming.
#include "output/formats/oiio_shared.h"

#include <array>
#include <cstring>
#include <string_view>

#include "output/formats/exr.h"
#include "output/formats/oiio_formats.h"

namespace fbtrace::output {
namespace {

using namespace std::string_view_literals;

// Any of them starts a file of the format, in OiioFormat order; none for Targa.
constexpr std::array<std::array<std::string_view, 4>, 8> kSignatures = {{
    {"\xff\xd8\xff"sv},                            // jpg
    {"II*\0"sv, "MM\0*"sv, "II+\0"sv, "MM\0+"sv},  // tif (classic and BigTIFF)
    {"II*\0"sv, "MM\0*"sv, "II+\0"sv, "MM\0+"sv},  // tifu
    {"#?RADIANCE"sv, "#?RGBE"sv},                  // hdr
    {"P6\n"sv, "P6 "sv, "P6\r"sv, "P6\t"sv},       // ppm
    {"\x89PNG\r\n\x1a\n"sv},                       // png
    {},                                            // tga
    {"BM"sv},                                      // bmp
}};

}  // namespace

bool sniff_oiio(OiioFormat f, std::span<const std::uint8_t> head) {
    for (std::string_view s : kSignatures[static_cast<std::size_t>(f)])
        if (!s.empty() && head.size() >= s.size() &&
            std::memcmp(head.data(), s.data(), s.size()) == 0)
            return true;
    return false;
}

bool sniff_exr(std::span<const std::uint8_t> head) {
    return head.size() >= 4 && head[0] == 0x76 && head[1] == 0x2f && head[2] == 0x31 &&
           head[3] == 0x01;
}

namespace exr_naming {

std::string prefix_of(fb::BufferId buffer, fb::UserContent content) {
    if (fb::is_user_buffer(buffer) && content != fb::UserContent::kMaterial)
        return std::string(fb::name_of(content));
    return std::string(fb::buffer_kind(buffer).exr_layer);
}

std::vector<std::string> suffixes(fb::DataTypeId type, bool main_colour_buffer) {
    const fb::DataTypeDesc& d = fb::data_type(type);
    switch (d.components) {
        case 4:
            return {"R", "G", "B", "A"};
        case 3:
            if (d.semantic == fb::Semantic::kColor) return {"R", "G", "B"};
            return {"X", "Y", "Z"};
        default:
            if (main_colour_buffer) return {"A"};
            return {""};
    }
}

std::string join(const std::string& prefix, const std::string& suffix) {
    if (prefix.empty()) return suffix;
    if (suffix.empty()) return prefix;
    return prefix + "." + suffix;
}

std::string label_of(const std::string& prefix, const std::vector<std::string>& suffixes) {
    if (!prefix.empty()) return prefix;
    std::string s;
    for (const std::string& x : suffixes)
        s += x;
    return s;
}

}  // namespace exr_naming

const std::vector<std::string_view>& exr_compress_modes() {
    static const std::vector<std::string_view> kModes = {"piz",   "zip", "none", "rle",  "zips",
                                                         "pxr24", "b44", "b44a", "dwaa", "dwab"};
    return kModes;
}

std::vector<std::string> exr_channel_names(fb::BufferId buffer, fb::DataTypeId type,
                                           fb::UserContent content, int components) {
    if (buffer == fb::BufferId::kDeep) return {"R", "G", "B", "A", "Z", "ZBack", "id", "tag"};
    if (fb::is_cryptomatte(buffer)) {
        const int count = components > 0 ? components : 2 * fb::kDefaultRanks;
        const std::string layer(fb::buffer_kind(buffer).exr_layer);
        std::vector<std::string> names;
        for (int c = 0; c < count; ++c) {
            char digits[3] = {static_cast<char>('0' + c / 4 / 10),
                              static_cast<char>('0' + c / 4 % 10), 0};
            names.push_back(layer + digits + "." + "RGBA"[c % 4]);
        }
        return names;
    }
    // Raster motion takes the names compositors look for (4 components: parse_options checks).
    if (fb::is_user_buffer(buffer) && fb::is_raster_motion(content)) {
        std::vector<std::string> names =
            content == fb::UserContent::kRasterMotion
                ? std::vector<std::string>{"forward.u", "forward.v", "backward.u", "backward.v"}
                : std::vector<std::string>{"Vector.X", "Vector.Y", "Vector.Z", "Vector.W"};
        names.resize(static_cast<std::size_t>(fb::data_type(type).components));
        return names;
    }
    const std::string prefix = exr_naming::prefix_of(buffer, content);
    std::vector<std::string> names;
    for (const std::string& s : exr_naming::suffixes(type, buffer == fb::BufferId::kRgba))
        names.push_back(exr_naming::join(prefix, s));
    return names;
}

}  // namespace fbtrace::output
