// Image files for the companion tools.
#include "tools/image_io.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "output/byte_sink.h"

namespace fbtrace::tools {
namespace {

using fb::Precision;
using fb::Semantic;

// Semantics that hold the same kind of data (colour with or without alpha count as one).
int kind(Semantic s) {
    switch (s) {
        case Semantic::kColorAlpha:
        case Semantic::kColor:
        case Semantic::kRgbe:
            return 0;
        case Semantic::kAlpha:
            return 1;
        default:
            return 2 + static_cast<int>(s);
    }
}

// Does a value of precision `from` survive a round trip through `to`?
bool keeps(Precision from, Precision to) {
    if (from == to) return true;
    switch (from) {
        case Precision::k8:
            return true;  // 16-bit, half and float all hold 8-bit values
        case Precision::k16:
            return to == Precision::kFloat;
        case Precision::kHalf:
            return to == Precision::kFloat;
        case Precision::kFloat:
            return false;
    }
    return false;
}

}  // namespace

const output::FormatDesc* format_for_path(const std::filesystem::path& path) {
    return output::find_format_by_extension(path.string());
}

namespace {

/// The whole file and the format that reads it; nullopt with `error` set if none does.
std::optional<std::pair<std::vector<std::uint8_t>, const output::FormatDesc*>> read_file(
    const std::filesystem::path& path, std::string& error) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        error = path.string() + ": cannot open: " + std::strerror(errno);
        return std::nullopt;
    }
    std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
    if (in.bad()) {
        error = path.string() + ": cannot read: " + std::strerror(errno);
        return std::nullopt;
    }
    const output::FormatDesc* f = output::detect_format(bytes, path.string());
    if (!f || !f->read) {
        error = path.string() + ": not a file of a format fbtrace reads";
        return std::nullopt;
    }
    return std::make_pair(std::move(bytes), f);
}

}  // namespace

std::optional<LoadedImage> load_image(const std::filesystem::path& path, std::string& error) {
    auto file = read_file(path, error);
    if (!file) return std::nullopt;
    auto image = file->second->read(file->first, path.string(), error);
    if (!image) return std::nullopt;
    return LoadedImage{std::move(*image), file->second};
}

std::optional<LoadedFile> load_file(const std::filesystem::path& path, std::string& error) {
    auto file = read_file(path, error);
    if (!file) return std::nullopt;
    const output::FormatDesc& f = *file->second;
    LoadedFile out;
    out.format = &f;
    out.file_size = file->first.size();
    out.layout = output::file_layout(f, file->first);
    out.layered = f.read_layers != nullptr;
    if (f.read_layers) {
        auto layers = f.read_layers(file->first, path.string(), error);
        if (!layers) return std::nullopt;
        out.layers = std::move(*layers);
        return out;
    }
    auto image = f.read(file->first, path.string(), error);
    if (!image) return std::nullopt;
    output::ImageLayer layer;
    layer.image = std::move(*image);
    out.layers.push_back(std::move(layer));
    return out;
}

bool save_image(const std::filesystem::path& path, const output::FormatDesc& format,
                const fb::TypedImage& image, const output::WriteOptions& options,
                std::string& error) {
    output::ByteSink sink;
    if (!sink.open_file(path) || !format.write(image, options, sink) || !sink.ok() ||
        !sink.commit()) {
        error = sink.error().empty() ? path.string() + ": write failed" : sink.error();
        sink.abandon();
        return false;
    }
    return true;
}

std::optional<fb::DataTypeId> best_type(const output::FormatDesc& format, fb::DataTypeId from) {
    if (output::accepts(format, from)) return from;
    const fb::DataTypeDesc& f = fb::data_type(from);
    std::optional<fb::DataTypeId> best_keeping, most_precise;
    for (fb::DataTypeId t : format.types) {
        const fb::DataTypeDesc& d = fb::data_type(t);
        if (kind(d.semantic) != kind(f.semantic)) continue;
        // Prefer the same component count (alpha kept), then precision.
        auto better = [&](std::optional<fb::DataTypeId> cur, bool by_small) {
            if (!cur) return true;
            const fb::DataTypeDesc& c = fb::data_type(*cur);
            const bool same_now = d.components == f.components,
                       same_cur = c.components == f.components;
            if (same_now != same_cur) return same_now;
            return by_small ? d.precision < c.precision : d.precision > c.precision;
        };
        if (keeps(f.precision, d.precision) && better(best_keeping, true)) best_keeping = t;
        if (better(most_precise, false)) most_precise = t;
    }
    return best_keeping ? best_keeping : most_precise;
}

bool load_files(std::span<const std::filesystem::path> paths, std::string_view tool,
                std::vector<LoadedFile>& out) {
    bool ok = true;
    out.reserve(out.size() + paths.size());
    for (const std::filesystem::path& p : paths) {
        std::string error;
        std::optional<LoadedFile> file = load_file(p, error);
        if (!file) {
            std::fprintf(stderr, "%.*s: error: %s\n", static_cast<int>(tool.size()), tool.data(),
                         error.c_str());
            ok = false;
            continue;
        }
        out.push_back(std::move(*file));
    }
    return ok;
}

bool is_readable_image(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::vector<std::uint8_t> head(64);  // enough for every format's signature
    in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
    const output::FormatDesc* f = output::detect_format(head, path.string());
    return f && f->read;
}

}  // namespace fbtrace::tools
