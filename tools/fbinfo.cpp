// fbinfo: what an image file holds (after mental ray's imf_info): fbinfo [-p] FILE...
// One block per file: format, resolution, type, components, bits, line order, compression,
// size; every layer of a multi-buffer file; with -p per-channel statistics and a luminance
// histogram. Exit 0 if every file was read, 2 if any was not (the others are still shown).
#include <cstdio>
#include <string>
#include <vector>

#include "tools/image_io.h"
#include "tools/image_kind.h"
#include "tools/image_stats.h"

namespace {

using namespace fbtrace;

constexpr const char* kUsage = "usage: fbinfo [-p] FILE...\n";

std::string joined(const std::vector<std::string_view>& names) {
    std::string s;
    for (std::string_view n : names) {
        if (!s.empty()) s += ' ';
        s += n;
    }
    return s;
}

/// Type, components and bits of one image, each line starting with `indent`.
void print_image(const output::ImageLayer& layer, bool from_file, const std::string& indent) {
    const fb::TypedImage& im = layer.image;
    const fb::DataTypeDesc& d = fb::data_type(im.type);
    const tools::KindDesc& kind = tools::kind_of(im.type);
    std::string names;
    if (from_file) {
        for (const std::string& c : layer.channels)
            names += (names.empty() ? "" : " ") + c;
    } else {
        names = joined(tools::words(kind.stored));
    }
    std::printf("%sresolution  %d x %d\n", indent.c_str(), im.width, im.height);
    std::printf("%stype        %s (%.*s)\n", indent.c_str(), std::string(d.name).c_str(),
                int(kind.kind.size()), kind.kind.data());
    std::printf("%scomponents  %d: %s\n", indent.c_str(), im.components(), names.c_str());
    const std::string_view words = tools::component_words(d.component);
    std::printf("%sbits        %d per component (%.*s)\n", indent.c_str(), d.bits,
                int(words.size()), words.data());
}

bool print_stats(const fb::TypedImage& image, const std::string& path, const std::string& indent) {
    std::string error;
    const std::optional<tools::ImageStats> stats = tools::image_stats(image, error);
    if (!stats) {
        std::fprintf(stderr, "fbinfo: error: %s: %s\n", path.c_str(), error.c_str());
        return false;
    }
    std::fputs(tools::format_stats(image, *stats, indent).c_str(), stdout);
    return true;
}

bool info(const std::string& path, bool stats) {
    std::string error;
    const std::optional<tools::LoadedFile> file = tools::load_file(path, error);
    if (!file) {
        std::fprintf(stderr, "fbinfo: error: %s\n", error.c_str());
        return false;
    }
    const output::FormatDesc& f = *file->format;
    std::printf("%s\n", path.c_str());
    std::printf("  format      %.*s (%.*s)\n", int(f.keyword.size()), f.keyword.data(),
                int(f.description.size()), f.description.data());
    const std::string_view order = output::line_order_name(file->layout.line_order);
    std::printf("  line order  %.*s\n", int(order.size()), order.data());
    std::printf("  compression %s\n", file->layout.compression.c_str());
    std::printf("  file size   %ju bytes\n", file->file_size);
    bool ok = true;
    if (!file->layered) {
        print_image(file->layers.front(), false, "  ");
        if (stats) ok = print_stats(file->layers.front().image, path, "  ");
        return ok;
    }
    std::printf("  layers      %zu\n", file->layers.size());
    for (const output::ImageLayer& layer : file->layers) {
        std::printf("  layer \"%s\"\n", layer.label.c_str());
        print_image(layer, true, "    ");
        if (!layer.convention.empty())
            std::printf("    convention  %s\n", layer.convention.c_str());
        if (stats) ok = print_stats(layer.image, path, "    ") && ok;
    }
    return ok;
}

}  // namespace

int main(int argc, char** argv) {
    bool stats = false;
    std::vector<std::string> files;
    bool options_done = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (!options_done && a == "-p") {
            stats = true;
        } else if (!options_done && (a == "--help" || a == "-h")) {
            std::printf("%s", kUsage);
            std::printf(
                "Prints each file's format, resolution, data type, components, bits per\n"
                "component, line order, compression and size, and every layer of a multi-buffer\n"
                "(exr) file.\n"
                "  -p   also per-channel min, max, mean, deviation and NaN/Inf counts, a Rec.709\n"
                "       luminance histogram of colour, label counts, depth hits\n");
            return 0;
        } else if (!options_done && a == "--") {
            options_done = true;
        } else if (!options_done && a.size() > 1 && a[0] == '-') {
            std::fprintf(stderr, "fbinfo: error: unknown option \"%s\"\n%s", a.c_str(), kUsage);
            return 2;
        } else {
            files.push_back(a);
        }
    }
    if (files.empty()) {
        std::fprintf(stderr, "%s", kUsage);
        return 2;
    }
    bool all = true;
    for (std::size_t i = 0; i < files.size(); ++i) {
        if (i) std::printf("\n");
        all = info(files[i], stats) && all;
        std::fflush(stdout);
    }
    return all ? 0 : 2;
}
