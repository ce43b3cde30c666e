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

bool write_file(const ResolvedStatement& rs, fb::FrameBufferSet& buffers,
                const ExecuteSettings& settings, Diagnostics& diags, ExecuteResult& result) {
    const OutputStatement& st = rs.statement;
    const TypeItem& item = rs.items.front();
    const fb::Plane* plane = buffers.find(item.buffer, item.mode);
    if (!plane) {
        diags.error(st.loc, "internal error: buffer " + in_quotes(fb::buffer_name(item.buffer)) +
                                " was not rendered for this statement");
        return false;
    }
    std::string error;
    auto image =
        fb::convert(*plane, buffers.width(), buffers.height(), item.type, settings.convert, error);
    if (!image) {
        diags.error(st.loc, "cannot convert to " + in_quotes(item.text) + ": " + error);
        return false;
    }
    if (image->width > rs.format->max_dimension || image->height > rs.format->max_dimension) {
        diags.error(st.loc, in_quotes(rs.format->keyword) + " cannot hold a " +
                                std::to_string(image->width) + "x" + std::to_string(image->height) +
                                " image (at most " + std::to_string(rs.format->max_dimension) +
                                " pixels a side)");
        return false;
    }
    WriteOptions options;
    options.quality = st.quality;
    options.compress = st.compress;
    ByteSink sink;
    // `null` keeps nothing: its writer runs on a memory sink and no file is created.
    const bool lasting = rs.format->keyword != "null";
    const std::filesystem::path path = output_path(settings.outdir, st.file);
    if (lasting && !sink.open_file(path)) {
        diags.error(st.loc, sink.error());
        return false;
    }
    if (!rs.format->write(*image, options, sink) || !sink.ok()) {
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
