// fbbench --write and --compress (see bench_write.h). OpenImageIO is linked here directly, for
// its own writers only: the product reaches it through output/formats (issue 13).
#include "tools/bench_write.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "framebuffers/convert.h"
#include "output/formats/format.h"
#include "renderer/sampler.h"

namespace fbtrace::tools {
namespace {

namespace fs = std::filesystem;

// A render-like plane of `components` floats (or labels) per pixel: gradients, a few flat
// regions and a little deterministic noise.
fb::Plane bench_plane(int components, bool integer, int w, int h) {
    fb::Plane p;
    p.components = components;
    p.integer = integer;
    const std::size_t n = static_cast<std::size_t>(w) * h * components;
    if (integer)
        p.labels.resize(n);
    else
        p.values.resize(n);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const bool object = (x / 240 + y / 270) % 3 != 0;
            const std::uint64_t r = render::mix64(static_cast<std::uint64_t>(y) * w + x);
            for (int c = 0; c < components; ++c) {
                const std::size_t i = p.index(w, x, y) + static_cast<std::size_t>(c);
                if (integer) {
                    p.labels[i] =
                        object ? static_cast<std::uint32_t>(x / 240 * 7 + y / 270 + 1) : 0;
                    continue;
                }
                const float noise = static_cast<float>(r >> (8 * c) & 255) / 255.0f * 0.02f;
                const float v = object ? 0.2f + 0.6f * x / w + 0.1f * c + noise : 0.0f;
                p.values[i] = components == 4 && c == 3 ? (object ? 1.0f : 0.0f) : v;
            }
        }
    return p;
}

// The best of `repeats` runs of `write` (false: it failed), in seconds; nullopt on failure.
std::optional<double> best_time(int repeats, const std::function<bool()>& write) {
    double best = 1e30;
    for (int r = 0; r < repeats; ++r) {
        const auto start = std::chrono::steady_clock::now();
        if (!write()) return std::nullopt;
        best = std::min(
            best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return best;
}

// Writes `image` with our writer of `f` into `path`; false with the message printed.
bool write_ours(const output::FormatDesc& f, const fb::TypedImage& image,
                const output::WriteOptions& options, const fs::path& path) {
    output::ByteSink sink;
    if (!sink.open_file(path) || !f.write(image, options, sink) || !sink.commit()) {
        std::fprintf(stderr, "fbbench: %s\n", sink.error().c_str());
        return false;
    }
    return true;
}

// OpenImageIO's writer of the formats it has one for, by our keyword: its file extension.
const std::map<std::string_view, std::string_view>& oiio_writers() {
    static const std::map<std::string_view, std::string_view> kWriters = {
        {"rla", "rla"}, {"rgb", "sgi"}, {"iff", "iff"},
        {"tga", "tga"}, {"bmp", "bmp"}, {"ppm", "ppm"},
    };
    return kWriters;
}

// The OpenImageIO type of a component type.
OIIO::TypeDesc oiio_type(fb::ComponentType c) {
    static const std::map<fb::ComponentType, OIIO::TypeDesc::BASETYPE> kTypes = {
        {fb::ComponentType::kU8, OIIO::TypeDesc::UINT8},
        {fb::ComponentType::kU16, OIIO::TypeDesc::UINT16},
        {fb::ComponentType::kU32, OIIO::TypeDesc::UINT32},
        {fb::ComponentType::kHalf, OIIO::TypeDesc::HALF},
        {fb::ComponentType::kFloat, OIIO::TypeDesc::FLOAT},
    };
    const auto it = kTypes.find(c);
    return it == kTypes.end() ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc(it->second);
}

// Writes `image`'s pixels (rows bottom to top) with OpenImageIO's own writer at the same type.
bool write_oiio(const fb::TypedImage& image, const fs::path& path) {
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path.string());
    const OIIO::TypeDesc type = oiio_type(image.component());
    const OIIO::ImageSpec spec(image.width, image.height, image.components(), type);
    if (!out || !out->open(path.string(), spec)) {
        std::fprintf(stderr, "fbbench: OpenImageIO cannot write %s: %s\n", path.c_str(),
                     out ? out->geterror().c_str() : OIIO::geterror().c_str());
        return false;
    }
    // Top row first: start at our last row and step backwards.
    const auto row = static_cast<OIIO::stride_t>(image.width) * image.components() *
                     static_cast<OIIO::stride_t>(type.size());
    const std::uint8_t* top = image.bytes.data() + static_cast<std::size_t>(image.height - 1) *
                                                       static_cast<std::size_t>(row);
    return out->write_image(type, top, OIIO::AutoStride, -row) && out->close();
}

// The converted image of `f`'s default type at its bench size, or nullopt (printed why).
std::optional<fb::TypedImage> bench_image(const output::FormatDesc& f, int w, int h) {
    const fb::DataTypeId t = output::default_type(f);
    const fb::DataTypeDesc& d = fb::data_type(t);
    const bool label = d.semantic == fb::Semantic::kLabel;
    const int components = d.buffer == fb::BufferId::kRgba ? 4
                           : d.components == 3 && !label   ? 3
                                                           : 1;
    std::string error;
    std::optional<fb::TypedImage> image =
        fb::convert(bench_plane(components, label, w, h), w, h, t, {}, error);
    if (!image)
        std::fprintf(stderr, "fbbench: %s: %s\n", std::string(f.keyword).c_str(), error.c_str());
    return image;
}

// `image` with each 8-bit component cut to its top two bits: at most 64 colours, so bmp
// writes it run-length coded (BI_RLE8).
fb::TypedImage few_colours(fb::TypedImage image) {
    for (std::uint8_t& v : image.bytes)
        v &= 0xc0;
    return image;
}

// One row of the --write table: ours, and OpenImageIO's where it has a writer.
bool write_row(const output::FormatDesc& f, std::string_view label, const fb::TypedImage& image,
               const fs::path& dir, int repeats) {
    const fs::path path = dir / ("bench." + std::string(f.keyword));
    const std::optional<double> ours =
        best_time(repeats, [&] { return write_ours(f, image, {}, path); });
    if (!ours) return false;
    const double mb = static_cast<double>(image.bytes.size()) / 1e6;
    const double file_mb = static_cast<double>(fs::file_size(path)) / 1e6;
    fs::remove(path);
    std::printf("%-9s %-8s %9.2f %9.2f %9.2f %9.1f", std::string(label).c_str(),
                std::string(fb::data_type(image.type).name).c_str(), mb, file_mb, *ours * 1e3,
                mb / *ours);
    const auto oiio = oiio_writers().find(f.keyword);
    if (oiio == oiio_writers().end()) {
        std::printf("\n");
        return true;
    }
    const fs::path theirs = dir / ("bench-oiio." + std::string(oiio->second));
    const std::optional<double> t = best_time(repeats, [&] { return write_oiio(image, theirs); });
    if (!t) return false;
    std::printf(" %9.2f %9.1f %7.2f\n", static_cast<double>(fs::file_size(theirs)) / 1e6, mb / *t,
                *t / *ours);
    fs::remove(theirs);
    return true;
}

}  // namespace

// Write throughput of every format's default type: converted once, then written to a file
// (temporary name, renamed) repeatedly; the best run counts. MB = 10^6 bytes of the converted
// pixels handed to the writer. ratio = OpenImageIO's time / ours (above 1: ours is faster).
int write_throughput(const fs::path& dir, int repeats, std::string_view only) {
    constexpr int kW = 1920, kH = 1080;
    std::printf(
        "fbbench --write: %dx%d (Quantel: its own frame), default type of each format, "
        "best of %d; OIIO: OpenImageIO %s's own writer, same pixels and type\n",
        kW, kH, repeats, OIIO_VERSION_STRING);
    std::printf("%-9s %-8s %9s %9s %9s %9s %9s %9s %7s\n", "format", "type", "pixel MB", "file MB",
                "ms", "MB/s", "OIIO MB", "OIIO MB/s", "ratio");
    for (const output::FormatDesc& f : output::formats()) {
        if (!f.lasting || (!only.empty() && f.keyword != only)) continue;
        const fb::DataTypeId t = output::default_type(f);
        // A format of one frame size (Quantel) is written at that size.
        const auto [w, h] = f.frame_size.first ? f.frame_size : std::pair{kW, kH};
        // A format that cannot hold the image (picture refuses every one) says so and is skipped.
        if (std::string why; !output::fits_size(f, w, h, t, why)) {
            std::printf("%-9s %-8s not written: %s\n", std::string(f.keyword).c_str(),
                        std::string(fb::data_type(t).name).c_str(), why.c_str());
            continue;
        }
        const std::optional<fb::TypedImage> image = bench_image(f, w, h);
        if (!image || !write_row(f, f.keyword, *image, dir, repeats)) return 1;
        // bmp codes images of at most 256 colours as BI_RLE8: that path too.
        if (f.keyword == "bmp" && !write_row(f, "bmp-rle8", few_colours(*image), dir, repeats))
            return 1;
    }
    return 0;
}

// File size against write time: exr at each of its compress modes, png at several qualities.
int compress_table(const fs::path& dir, int repeats) {
    constexpr int kW = 1920, kH = 1080;
    std::printf("fbbench --compress: %dx%d, default type of each format, best of %d\n", kW, kH,
                repeats);
    std::printf("%-4s %-10s %-8s %9s %9s %9s %9s\n", "fmt", "setting", "type", "pixel MB",
                "file MB", "ms", "MB/s");
    struct Setting {
        std::string_view format;
        std::string label;
        output::WriteOptions options;
    };
    std::vector<Setting> settings;
    const output::FormatDesc* exr = output::find_format("exr");
    const output::FormatDesc* png = output::find_format("png");
    if (!exr || !png) return 1;
    settings.push_back({"exr", "default", {}});
    for (std::string_view mode : exr->compress_modes) {
        output::WriteOptions o;
        o.compress = mode;
        settings.push_back({"exr", std::string(mode), o});
    }
    settings.push_back({"png", "default", {}});
    for (int q : {1, 10, 25, 50, 75, 90, 100}) {
        output::WriteOptions o;
        o.quality = q;
        settings.push_back({"png", "quality " + std::to_string(q), o});
    }
    std::map<std::string_view, fb::TypedImage> images;
    for (const output::FormatDesc* f : {exr, png}) {
        std::optional<fb::TypedImage> image = bench_image(*f, kW, kH);
        if (!image) return 1;
        images[f->keyword] = std::move(*image);
    }
    for (const Setting& s : settings) {
        const output::FormatDesc& f = *output::find_format(s.format);
        const fb::TypedImage& image = images.at(s.format);
        const fs::path path = dir / ("bench-compress." + std::string(s.format));
        const std::optional<double> t =
            best_time(repeats, [&] { return write_ours(f, image, s.options, path); });
        if (!t) return 1;
        const double mb = static_cast<double>(image.bytes.size()) / 1e6;
        std::printf("%-4s %-10s %-8s %9.2f %9.2f %9.2f %9.1f\n", std::string(s.format).c_str(),
                    s.label.c_str(), std::string(fb::data_type(image.type).name).c_str(), mb,
                    static_cast<double>(fs::file_size(path)) / 1e6, *t * 1e3, mb / *t);
        fs::remove(path);
    }
    return 0;
}

}  // namespace fbtrace::tools
