// fbconvert: any readable image to any writable format and type (after mental ray's
// imf_copy): fbconvert IN OUT [FORMAT [TYPE]] [--gamma G] [--dither] [--quality Q].
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "framebuffers/convert.h"
#include "tools/image_io.h"

namespace {

constexpr const char* kUsage =
    "usage: fbconvert IN OUT [FORMAT [TYPE]] [--gamma G] [--dither] [--quality Q]\n"
    "  FORMAT defaults to OUT's extension; TYPE to the input's type if FORMAT holds it, else\n"
    "  the type of FORMAT that keeps every value (see fbtrace --list-formats).\n";

// Builds a message from pieces (GCC 12 warns falsely on `"literal" + std::string`).
template <class... Parts>
std::string cat(const Parts&... parts) {
    std::string s;
    (s += ... += parts);
    return s;
}

int usage(const std::string& message) {
    std::fprintf(stderr, "fbconvert: error: %s\n%s", message.c_str(), kUsage);
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace fbtrace;
    std::vector<std::string> positional;
    fb::ConvertOptions convert;
    convert.colorclip = fb::ColorClip::kRaw;  // keep every channel as the input has it
    output::WriteOptions write;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::printf("%s", kUsage);
            return 0;
        } else if (a == "--gamma" && i + 1 < argc) {
            char* end = nullptr;
            convert.gamma = std::strtof(argv[++i], &end);
            if (*end || !(convert.gamma > 0)) return usage("--gamma needs a positive number");
        } else if (a == "--dither") {
            convert.dither = true;
        } else if (a == "--quality" && i + 1 < argc) {
            char* end = nullptr;
            const long q = std::strtol(argv[++i], &end, 10);
            if (*end || q < 1 || q > 100) return usage("--quality needs an integer 1..100");
            write.quality = static_cast<int>(q);
        } else if (!a.empty() && a[0] == '-') {
            return usage(cat("unknown option \"", a, "\""));
        } else {
            positional.push_back(a);
        }
    }
    if (positional.size() < 2 || positional.size() > 4) return usage("give IN and OUT");
    std::string error;
    auto in = tools::load_image(positional[0], error);
    if (!in) {
        std::fprintf(stderr, "fbconvert: error: %s\n", error.c_str());
        return 2;
    }
    const output::FormatDesc* format = positional.size() > 2
                                           ? output::find_format(positional[2])
                                           : tools::format_for_path(positional[1]);
    if (!format)
        return usage(positional.size() > 2
                         ? cat("unknown format \"", positional[2], "\"")
                         : cat("cannot tell the format from \"", positional[1], "\": name it"));
    std::optional<fb::DataTypeId> type;
    if (positional.size() > 3) {
        type = fb::find_data_type(positional[3]);
        if (!type) return usage(cat("unknown type \"", positional[3], "\""));
        if (!output::accepts(*format, *type))
            return usage(cat("\"", std::string(format->keyword), "\" does not accept type \"",
                             positional[3], "\" (accepted: ", output::accepted_list(*format), ")"));
    } else {
        type = tools::best_type(*format, in->image.type);
        if (!type) {
            std::fprintf(stderr,
                         "fbconvert: error: \"%s\" holds no type for %s data (accepted: %s)\n",
                         std::string(format->keyword).c_str(),
                         std::string(fb::data_type(in->image.type).name).c_str(),
                         output::accepted_list(*format).c_str());
            return 2;
        }
    }
    if (in->image.width > format->max_dimension || in->image.height > format->max_dimension) {
        std::fprintf(stderr,
                     "fbconvert: error: \"%s\" cannot hold a %dx%d image (at most %d a side)\n",
                     std::string(format->keyword).c_str(), in->image.width, in->image.height,
                     format->max_dimension);
        return 2;
    }
    auto plane = fb::to_plane(in->image, error);
    std::optional<fb::TypedImage> out;
    if (plane) out = fb::convert(*plane, in->image.width, in->image.height, *type, convert, error);
    if (!out) {
        std::fprintf(stderr, "fbconvert: error: %s: %s\n", positional[0].c_str(), error.c_str());
        return 2;
    }
    if (!tools::save_image(positional[1], *format, *out, write, error)) {
        std::fprintf(stderr, "fbconvert: error: %s\n", error.c_str());
        return 1;
    }
    return 0;
}
