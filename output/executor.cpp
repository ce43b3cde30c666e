// Executor: runs validated output statements in order on the resolved frame buffers.
#include "output/executor.h"

#include <unistd.h>

#include <cstdlib>
#include <exception>
#include <system_error>

#include "framebuffers/buffer_kind.h"
#include "framebuffers/buffer_precision.h"
#include "framebuffers/data_type.h"
#include "output/byte_sink.h"
#include "output/message.h"
#include "output/shader_call.h"

namespace fbtrace::output {

std::filesystem::path output_path(const std::filesystem::path& outdir, const std::string& file) {
    const std::filesystem::path p(file);
    if (p.is_absolute() || outdir.empty()) return p;
    return outdir / p;
}

namespace {

/// The conversion a format's files need: a format with a fixed alpha rule overrides
/// `premultiply` (OpenEXR is always associated, PNG always straight). RGBE has no alpha: its
/// bytes are the same in every format, as `premultiply` says.
fb::ConvertOptions conversion_for(const FormatDesc& f, fb::DataTypeId type, fb::ConvertOptions o) {
    if (type == fb::DataTypeId::kRgbe) return o;
    if (f.alpha == AlphaStore::kAssociated) o.premultiply = true;
    if (f.alpha == AlphaStore::kUnassociated) o.premultiply = false;
    return o;
}

/// The scan lines of one field (`even`: 0, 2, 4 … counted from the top; `odd`: 1, 3, 5 …), in
/// the image's own bottom-to-top order.
fb::TypedImage field_of(const fb::TypedImage& image, Field field) {
    const int first = field == Field::kEven ? 0 : 1;  // lines counted from the top
    const int rows = (image.height - first + 1) / 2;
    fb::TypedImage out;
    out.allocate(image.type, image.width, rows);
    const std::size_t row_bytes = image.bytes.size() / static_cast<std::size_t>(image.height);
    for (int k = 0; k < rows; ++k) {
        const int from = image.height - 1 - (first + 2 * k);  // bottom-up row of field line k
        const int to = rows - 1 - k;
        std::memcpy(out.bytes.data() + static_cast<std::size_t>(to) * row_bytes,
                    image.bytes.data() + static_cast<std::size_t>(from) * row_bytes, row_bytes);
    }
    return out;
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
    // A framebuffer block's `premultiplied` overrides the options' `premultiply`.
    fb::ConvertOptions wanted = settings.convert;
    if (st.premultiplied) wanted.premultiply = *st.premultiplied;
    // A multi-type statement converts every item and hands them to the format together.
    std::vector<fb::TypedImage> images;
    images.reserve(rs.items.size());
    for (const TypeItem& item : rs.items) {
        const fb::ConvertOptions conv = conversion_for(format, item.type, wanted);
        std::optional<fb::TypedImage> image = convert_item(rs, item, buffers, conv, diags);
        if (!image) return false;
        images.push_back(st.field == Field::kFrame ? std::move(*image)
                                                   : field_of(*image, st.field));
    }
    WriteOptions options;
    options.quality = st.quality;
    options.compress = st.compress;
    options.premultiplied = conversion_for(format, fb::DataTypeId::kRgba, wanted).premultiply;
    options.dpi = st.dpi;
    ByteSink sink;
    // `null` keeps nothing: its writer runs on a memory sink and no file is created.
    const bool lasting = format.lasting;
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

// The C ABI states its buffer kinds itself (fbtrace_shader.h stays plain C); they must be the
// buffer-kind table's ids.
static_assert(fb::buffer_kind(fb::BufferId::kRgba).abi_id == FB_BUFFER_RGBA);
static_assert(fb::buffer_kind(fb::BufferId::kZ).abi_id == FB_BUFFER_Z);
static_assert(fb::buffer_kind(fb::BufferId::kN).abi_id == FB_BUFFER_N);
static_assert(fb::buffer_kind(fb::BufferId::kM).abi_id == FB_BUFFER_M);
static_assert(fb::buffer_kind(fb::BufferId::kTag).abi_id == FB_BUFFER_TAG);
static_assert(fb::buffer_kind(fb::BufferId::kCoverage).abi_id == FB_BUFFER_COVERAGE);
constexpr bool user_abi_ids_match() {
    for (int n = 0; n < fb::kUserBufferCount; ++n)
        if (fb::buffer_kind(fb::user_buffer(n)).abi_id != FB_BUFFER_USER0 + n) return false;
    return true;
}
static_assert(user_abi_ids_match(), "fbN must be FB_BUFFER_USER0 + N");

// What a running shader's host callbacks reach.
struct HostContext {
    Diagnostics* diags;
    SourceLoc loc;
    std::string shader;
};

void host_report(void* context, int32_t severity, const char* message) {
    auto* c = static_cast<HostContext*>(context);
    std::string text = "output shader " + in_quotes(c->shader) + ": " + (message ? message : "");
    if (severity >= FB_SEVERITY_ERROR)
        c->diags->error(c->loc, std::move(text));
    else if (severity == FB_SEVERITY_WARNING)
        c->diags->warning(c->loc, std::move(text));
    else
        c->diags->note(c->loc, std::move(text));
}

int32_t host_should_abort(void*) {
    return 0;
}

bool run_shader(const ResolvedStatement& rs, fb::FrameBufferSet& buffers,
                const ExecuteSettings& settings, Diagnostics& diags) {
    const ShaderCall& call = *rs.call;
    const FbShaderDesc& d = *call.shader->desc;
    // Every buffer of the frame as a view; the statement's own type list as targets.
    std::vector<FbImage> images;
    std::vector<std::string> names;  // data types of user buffers, alive during the run
    for (fb::Plane& p : buffers.planes()) {
        FbImage im{};
        im.kind = fb::buffer_kind(p.buffer).abi_id;
        im.interpolate = p.mode == fb::Interp::kInterpolate ? 1 : 0;
        im.component = p.integer ? FB_COMPONENT_UINT32 : FB_COMPONENT_FLOAT32;
        im.components = p.components;
        im.width = buffers.width();
        im.height = buffers.height();
        im.pixel_stride = static_cast<ptrdiff_t>(p.components) * 4;
        im.row_stride = im.pixel_stride * buffers.width();
        im.data =
            p.integer ? static_cast<void*>(p.labels.data()) : static_cast<void*>(p.values.data());
        if (fb::is_user_buffer(p.buffer)) {
            const fb::UserBufferDecl& u = settings.user[fb::user_index(p.buffer)];
            im.data_type = fb::data_type(u.type).name.data();
            im.content = fb::name_of(u.content).data();
        }
        images.push_back(im);
    }
    std::vector<int32_t> targets;
    for (const TypeItem& item : rs.items) {
        const fb::Plane* plane = buffers.find(item.buffer, item.mode);
        for (std::size_t i = 0; i < buffers.planes().size(); ++i)
            if (&buffers.planes()[i] == plane) targets.push_back(static_cast<int32_t>(i));
    }
    FbImages view{static_cast<int32_t>(images.size()), images.data(),
                  static_cast<int32_t>(targets.size()), targets.data()};
    const FbParams params{static_cast<int32_t>(call.params.size()), call.params.data()};
    HostContext context{&diags, rs.statement.loc, d.name};
    const FbHost host{FB_SHADER_ABI_VERSION, &context,         host_report,
                      host_should_abort,     &settings.camera, settings.frame};
    int32_t status = FB_STATUS_ERROR;
    try {
        status = d.run(&host, &view, &params);
    } catch (const std::exception& e) {
        host_report(&context, FB_SEVERITY_ERROR, e.what());
    } catch (...) {
        host_report(&context, FB_SEVERITY_ERROR, "threw an exception");
    }
    if (status == FB_STATUS_OK) return true;
    diags.error(rs.statement.loc, "output shader " + in_quotes(d.name) + " (" +
                                      call.shader->library + ") " +
                                      (status == FB_STATUS_ABORTED ? "was aborted" : "failed") +
                                      "; later statements see the buffers as it left them");
    return false;
}

}  // namespace

ExecuteResult execute(const std::vector<ResolvedStatement>& statements, fb::FrameBufferSet& buffers,
                      const ExecuteSettings& settings, Diagnostics& diags) {
    ExecuteResult result;
    // 8- and 16-bit buffers hold clamped, quantized values (SPEC.md §1); that is what shaders
    // see and what they leave. Files before the first shader convert from the resolved floats,
    // which gives the same bytes (buffer_precision.h), so the rounding waits for a shader.
    const auto hold = [&] {
        for (fb::Plane& p : buffers.planes())
            fb::hold_precision(p, buffers.width(), buffers.height(), settings.user,
                               settings.convert);
    };
    bool held = false;
    for (const ResolvedStatement& rs : statements) {
        if (rs.statement.kind == StatementKind::kShader) {
            if (!settings.output_shaders || !rs.call) continue;  // `output off`
            if (!held) hold();
            held = true;
            if (!run_shader(rs, buffers, settings, diags)) result.ok = false;
            hold();
            continue;
        }
        if (rs.statement.kind != StatementKind::kFile) continue;
        if (!write_file(rs, buffers, settings, diags, result)) result.ok = false;
    }
    return result;
}

bool prepare_folders(const std::vector<ResolvedStatement>& statements,
                     const std::filesystem::path& outdir, Diagnostics& diags) {
    bool ok = true;
    std::vector<std::filesystem::path> checked;
    auto usable = [&](const std::filesystem::path& dir, const SourceLoc* loc,
                      const std::string& what) {
        const std::filesystem::path folder = dir.empty() ? std::filesystem::path(".") : dir;
        for (const auto& c : checked)
            if (c == folder) return true;
        std::error_code ec;
        std::filesystem::create_directories(folder, ec);
        std::string problem;
        if (ec) {
            problem = "cannot create folder " + in_quotes(folder.string()) + ": " + ec.message();
        } else {
            // Creating a file is the only test that holds for root and read-only mounts alike.
            std::string probe = (folder / ".fbtrace-probe-XXXXXX").string();
            const int fd = mkstemp(probe.data());
            if (fd < 0) {
                problem = "cannot write in folder " + in_quotes(folder.string()) + ": " +
                          std::generic_category().message(errno);
            } else {
                close(fd);
                unlink(probe.c_str());
            }
        }
        if (!problem.empty()) {
            diags.error(loc ? *loc : SourceLoc{}, what + ": " + problem);
            return false;
        }
        checked.push_back(folder);
        return true;
    };
    if (!outdir.empty() && !usable(outdir, nullptr, "--outdir")) return false;
    for (const ResolvedStatement& rs : statements) {
        const OutputStatement& st = rs.statement;
        if (st.kind != StatementKind::kFile || !rs.format || !rs.format->lasting) continue;
        const std::filesystem::path path = output_path(outdir, st.file);
        if (!usable(path.parent_path(), &st.loc,
                    "output " + in_quotes(st.format) + " " + in_quotes(st.file)))
            ok = false;
    }
    return ok;
}

}  // namespace fbtrace::output
