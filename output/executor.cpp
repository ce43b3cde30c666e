// Executor: runs validated output statements in order on the resolved frame buffers.
#include "output/executor.h"

#include "output/byte_sink.h"
#include "output/message.h"

namespace fbtrace::output {

std::filesystem::path output_path(const std::filesystem::path& outdir, const std::string& file) {
    const std::filesystem::path p(file);
    if (p.is_absolute() || outdir.empty()) return p;
    return outdir / p;
}

namespace {

/// The conversion a format's files need: a format with a fixed alpha rule overrides
/// `premultiply` (OpenEXR is always associated, PNG always straight).
fb::ConvertOptions conversion_for(const FormatDesc& f, fb::ConvertOptions o) {
    if (f.alpha == AlphaStore::kAssociated) o.premultiply = true;
    if (f.alpha == AlphaStore::kUnassociated) o.premultiply = false;
    return o;
}

/// One item's plane converted to its type; nullopt after reporting.
std::optional<fb::TypedImage> convert_item(const ResolvedStatement& rs, const TypeItem& item,
                                           const fb::FrameBufferSet& buffers,
                                           const fb::ConvertOptions& conv, Diagnostics& diags) {
    const OutputStatement& st = rs.statement;
    const fb::Plane* plane = buffers.find(item.buffer, item.mode);
    if (!plane) {
        diags.error(st.loc, "internal error: buffer " + in_quotes(fb::buffer_name(item.buffer)) +
                                " was not rendered for this statement");
        return std::nullopt;
    }
    std::string error;
    auto image = fb::convert(*plane, buffers.width(), buffers.height(), item.type, conv, error);
    if (!image) {
        diags.error(st.loc, "cannot convert to " + in_quotes(item.text) + ": " + error);
        return std::nullopt;
    }
    // Validation checked the size already; this guards callers that skipped it.
    if (!fits_size(*rs.format, image->width, image->height, image->type, error)) {
        diags.error(st.loc, error);
        return std::nullopt;
    }
    return image;
}

bool write_file(const ResolvedStatement& rs, fb::FrameBufferSet& buffers,
                const ExecuteSettings& settings, Diagnostics& diags, ExecuteResult& result) {
    const OutputStatement& st = rs.statement;
    const FormatDesc& format = *rs.format;
    const fb::ConvertOptions conv = conversion_for(format, settings.convert);
    // A multi-type statement converts every item and hands them to the format together.
    std::vector<fb::TypedImage> images;
    images.reserve(rs.items.size());
    for (const TypeItem& item : rs.items) {
        std::optional<fb::TypedImage> image = convert_item(rs, item, buffers, conv, diags);
        if (!image) return false;
        images.push_back(std::move(*image));
    }
    WriteOptions options;
    options.quality = st.quality;
    options.compress = st.compress;
    options.premultiplied = conv.premultiply;
    ByteSink sink;
    // `null` keeps nothing: its writer runs on a memory sink and no file is created.
    const bool lasting = format.keyword != "null";
    const std::filesystem::path path = output_path(settings.outdir, st.file);
    if (lasting && !sink.open_file(path)) {
        diags.error(st.loc, sink.error());
        return false;
    }
    bool written = false;
    if (format.multi_type) {
        std::vector<Layer> layers;
        for (std::size_t i = 0; i < rs.items.size(); ++i)
            layers.push_back({rs.items[i].buffer, rs.items[i].mode,
                              i < rs.contents.size() ? rs.contents[i] : fb::UserContent::kMaterial,
                              &images[i]});
        written = format.write_layers(layers, options, sink);
    } else {
        written = format.write(images.front(), options, sink);
    }
    if (!written || !sink.ok()) {
        diags.error(st.loc, sink.error().empty() ? path.string() + ": write failed" : sink.error());
        sink.abandon();
        return false;
    }
    if (lasting) {
        if (!sink.commit()) {
            diags.error(st.loc, sink.error());
            return false;
        }
        result.written.push_back(path);
    }
    return true;
}

}  // namespace

ExecuteResult execute(const std::vector<ResolvedStatement>& statements, fb::FrameBufferSet& buffers,
                      const ExecuteSettings& settings, Diagnostics& diags) {
    ExecuteResult result;
    for (const ResolvedStatement& rs : statements) {
        if (rs.statement.kind == StatementKind::kShader) {
            if (settings.output_shaders)
                diags.warn_once("output shader", rs.statement.loc,
                                "output shader " + in_quotes(rs.statement.shader) +
                                    " skipped: this version runs no output shaders");
            continue;
        }
        if (rs.statement.kind != StatementKind::kFile) continue;
        if (!write_file(rs, buffers, settings, diags, result)) result.ok = false;
    }
    return result;
}

}  // namespace fbtrace::output
