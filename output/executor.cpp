// Executor: runs validated output statements in order on the resolved frame buffers.
#include "output/executor.h"

#include <unistd.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <deque>
#include <exception>
#include <mutex>
#include <span>
#include <system_error>

#include "framebuffers/buffer_kind.h"
#include "framebuffers/buffer_precision.h"
#include "framebuffers/data_type.h"
#include "output/byte_sink.h"
#include "output/fault_point.h"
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

/// One conversion of a plane: the same key gives the same bytes, so statements that share it
/// convert once.
struct ConversionKey {
    const fb::Plane* plane = nullptr;  // nullptr: the buffer was not rendered
    fb::DataTypeId type = fb::DataTypeId::kRgba;
    fb::ConvertOptions options;

    bool operator==(const ConversionKey&) const = default;
};

/// The conversion each item of a file statement needs.
std::vector<ConversionKey> conversion_keys(const ResolvedStatement& rs,
                                           const fb::FrameBufferSet& buffers,
                                           const ExecuteSettings& settings) {
    // A framebuffer block's `premultiplied` overrides the options' `premultiply`.
    fb::ConvertOptions wanted = settings.convert;
    if (rs.statement.premultiplied) wanted.premultiply = *rs.statement.premultiplied;
    std::vector<ConversionKey> keys;
    for (const TypeItem& item : rs.items) {
        fb::ConvertOptions options = conversion_for(*rs.format, item.type, wanted);
        if (fb::is_cryptomatte(item.buffer)) {
            options.ranks = rs.statement.ranks.value_or(fb::kDefaultRanks);
            options.rank_data = rs.statement.rank_data;
        }
        keys.push_back(
            {buffers.find(item.buffer, item.mode), fb::canonical_type(item.type), options});
    }
    return keys;
}

/// The converted images of the file statements between two shaders. Each is made by the first
/// statement that needs it (the others wait for it) and dropped when the last statement that
/// reads it is done, so an image lives only while some statement still needs it.
class ConversionCache {
  public:
    ConversionCache(std::span<const ResolvedStatement* const> statements,
                    const fb::FrameBufferSet& buffers, const ExecuteSettings& settings)
        : buffers_(buffers) {
        for (const ResolvedStatement* rs : statements)
            for (const ConversionKey& key : conversion_keys(*rs, buffers, settings))
                if (key.plane) ++entry(key).readers;
    }

    /// The image of `key`, converting it on first use; nullptr with `error` set if the plane
    /// cannot supply the type.
    const fb::TypedImage* get(const ConversionKey& key, std::string& error) {
        Entry& e = entry(key);
        std::call_once(e.once, [&] {
            e.converted = fb::convert_into(*key.plane, buffers_.width(), buffers_.height(),
                                           key.type, key.options, e.image, e.error);
            fault_point(FaultStage::kConvert, fb::data_type(key.type).name);
        });
        error = e.error;
        return e.converted ? &e.image : nullptr;
    }

    /// One reader of `key` is done with it; the last frees the image.
    void release(const ConversionKey& key) {
        Entry& e = entry(key);
        if (e.readers.fetch_sub(1, std::memory_order_acq_rel) == 1) e.image = {};
    }

  private:
    struct Entry {
        ConversionKey key;
        std::atomic<int> readers{0};
        std::once_flag once;
        bool converted = false;
        fb::TypedImage image;
        std::string error;
    };

    // Entries are all made by the constructor, before any statement runs; later look-ups only
    // read the list.
    Entry& entry(const ConversionKey& key) {
        for (Entry& e : entries_)
            if (e.key == key) return e;
        Entry& e = entries_.emplace_back();
        e.key = key;
        return e;
    }

    const fb::FrameBufferSet& buffers_;
    std::deque<Entry> entries_;  // a deque: entries hold a once_flag and never move
};

/// What one file statement did, kept until the statements before it have reported theirs.
struct FileOutcome {
    Diagnostics diags;
    std::optional<std::filesystem::path> written;
    bool ok = true;
};

/// One item's converted image; nullptr after reporting.
const fb::TypedImage* convert_item(const ResolvedStatement& rs, const TypeItem& item,
                                   const ConversionKey& key, ConversionCache& cache,
                                   Diagnostics& diags) {
    const OutputStatement& st = rs.statement;
    if (!key.plane) {
        diags.error(st.loc, "internal error: buffer " + in_quotes(fb::buffer_name(item.buffer)) +
                                " was not rendered for this statement");
        return nullptr;
    }
    std::string error;
    const fb::TypedImage* image = cache.get(key, error);
    if (!image) {
        diags.error(st.loc, "cannot convert to " + in_quotes(item.text) + ": " + error);
        return nullptr;
    }
    // Validation checked the size already; this guards callers that skipped it.
    if (!fits_size(*rs.format, image->width, image->height, image->type, error)) {
        diags.error(st.loc, error);
        return nullptr;
    }
    return image;
}

// A file sink's steps are the fault tests' write points (output/fault_point.h).
void write_step(const char* step, const std::filesystem::path& target) {
    fault_point(FaultStage::kWrite, std::string(step) + " " + target.string());
}

/// Hands the statement's images to its format and commits the file.
bool encode_file(const ResolvedStatement& rs, std::span<const fb::TypedImage* const> images,
                 const ExecuteSettings& settings, FileOutcome& outcome) {
    const OutputStatement& st = rs.statement;
    const FormatDesc& format = *rs.format;
    fb::ConvertOptions wanted = settings.convert;
    if (st.premultiplied) wanted.premultiply = *st.premultiplied;
    WriteOptions options;
    options.quality = st.quality;
    options.compress = st.compress;
    options.premultiplied = conversion_for(format, fb::DataTypeId::kRgba, wanted).premultiply;
    options.dpi = st.dpi;
    options.infinite_depth = st.infinite_depth;
    options.crypto = settings.crypto;
    options.rank_data = st.rank_data;
    ByteSink sink;
    // `null` keeps nothing: its writer runs on a memory sink and no file is created.
    const bool lasting = format.lasting;
    const std::filesystem::path path = output_path(settings.outdir, st.file);
    if (faults_armed()) sink.set_step_hook(write_step);
    if (lasting && !sink.open_file(path)) {
        outcome.diags.error(st.loc, sink.error());
        return false;
    }
    bool written = false;
    if (format.multi_type) {
        std::vector<Layer> layers;
        for (std::size_t i = 0; i < rs.items.size(); ++i)
            layers.push_back({rs.items[i].buffer, rs.items[i].mode,
                              i < rs.contents.size() ? rs.contents[i] : fb::UserContent::kMaterial,
                              images[i]});
        written = format.write_layers(layers, options, sink);
    } else {
        written = format.write(*images.front(), options, sink);
    }
    if (!written || !sink.ok()) {
        outcome.diags.error(st.loc,
                            sink.error().empty() ? path.string() + ": write failed" : sink.error());
        sink.abandon();
        return false;
    }
    if (lasting) {
        if (!sink.commit()) {
            outcome.diags.error(st.loc, sink.error());
            return false;
        }
        outcome.written = path;
    }
    return true;
}

/// Converts a file statement's items (through the cache) and writes its file.
bool write_file(const ResolvedStatement& rs, const fb::FrameBufferSet& buffers,
                const ExecuteSettings& settings, ConversionCache& cache, FileOutcome& outcome) {
    const std::vector<ConversionKey> keys = conversion_keys(rs, buffers, settings);
    // Every key this statement counted is released, however far it got.
    struct Release {
        ConversionCache& cache;
        const std::vector<ConversionKey>& keys;
        ~Release() {
            for (const ConversionKey& key : keys)
                if (key.plane) cache.release(key);
        }
    } release{cache, keys};
    // A multi-type statement converts every item and hands them to the format together.
    std::vector<const fb::TypedImage*> images;
    std::vector<fb::TypedImage> fields;  // the statement's own copies of one field's lines
    fields.reserve(rs.items.size());
    for (std::size_t i = 0; i < rs.items.size(); ++i) {
        const fb::TypedImage* image = convert_item(rs, rs.items[i], keys[i], cache, outcome.diags);
        if (!image) return false;
        if (rs.statement.field != Field::kFrame) {
            fields.push_back(field_of(*image, rs.statement.field));
            image = &fields.back();
        }
        images.push_back(image);
    }
    return encode_file(rs, images, settings, outcome);
}

// The C ABI states its buffer kinds itself (fbtrace_shader.h stays plain C); they must be the
// buffer-kind table's ids.
static_assert(fb::buffer_kind(fb::BufferId::kRgba).abi_id == FB_BUFFER_RGBA);
static_assert(fb::buffer_kind(fb::BufferId::kZ).abi_id == FB_BUFFER_Z);
static_assert(fb::buffer_kind(fb::BufferId::kN).abi_id == FB_BUFFER_N);
static_assert(fb::buffer_kind(fb::BufferId::kM).abi_id == FB_BUFFER_M);
static_assert(fb::buffer_kind(fb::BufferId::kTag).abi_id == FB_BUFFER_TAG);
static_assert(fb::buffer_kind(fb::BufferId::kCoverage).abi_id == FB_BUFFER_COVERAGE);
static_assert(fb::buffer_kind(fb::BufferId::kCryptoObject).abi_id == FB_BUFFER_CRYPTO_OBJECT);
static_assert(fb::buffer_kind(fb::BufferId::kCryptoMaterial).abi_id == FB_BUFFER_CRYPTO_MATERIAL);
static_assert(fb::buffer_kind(fb::BufferId::kCryptoLabel).abi_id == FB_BUFFER_CRYPTO_LABEL);
static_assert(fb::buffer_kind(fb::BufferId::kDeep).abi_id == FB_BUFFER_DEEP);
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

namespace {

/// The file a lasting statement writes, spelled one way for every name of it; empty for
/// statements that write no file.
std::string file_identity(const ResolvedStatement& rs, const std::filesystem::path& outdir) {
    if (!rs.format->lasting) return "";
    const std::filesystem::path path = output_path(outdir, rs.statement.file);
    std::error_code ec;
    const std::filesystem::path same = std::filesystem::weakly_canonical(path, ec);
    return (ec ? path.lexically_normal() : same).string();
}

/// The statements of `stretch` grouped by the file they write, each group in statement order:
/// groups touch different files and run in parallel; within a group the later statement
/// commits last and wins, as when everything ran in order. Statements without a file are
/// groups of one.
std::vector<std::vector<std::size_t>> file_groups(std::span<const ResolvedStatement* const> stretch,
                                                  const std::filesystem::path& outdir) {
    std::vector<std::vector<std::size_t>> groups;
    std::vector<std::string> names;  // the file of each group
    for (std::size_t i = 0; i < stretch.size(); ++i) {
        const std::string name = file_identity(*stretch[i], outdir);
        const auto same = std::find(names.begin(), names.end(), name);
        if (name.empty() || same == names.end()) {
            groups.push_back({i});
            names.push_back(name);
        } else {
            groups[static_cast<std::size_t>(same - names.begin())].push_back(i);
        }
    }
    return groups;
}

/// Runs the file statements between two shaders (they read the buffers and never change
/// them), file groups in parallel, and reports their messages and files in statement order.
void write_stretch(std::span<const ResolvedStatement* const> stretch,
                   const fb::FrameBufferSet& buffers, const ExecuteSettings& settings,
                   Diagnostics& diags, ExecuteResult& result) {
    if (stretch.empty()) return;
    ConversionCache cache(stretch, buffers, settings);
    std::vector<FileOutcome> outcomes(stretch.size());
    const std::vector<std::vector<std::size_t>> groups = file_groups(stretch, settings.outdir);
    // One group per task: at most as many statements (and their images) in flight as threads.
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, groups.size(), 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t g = r.begin(); g != r.end(); ++g)
                for (const std::size_t i : groups[g])
                    outcomes[i].ok = write_file(*stretch[i], buffers, settings, cache, outcomes[i]);
        },
        tbb::simple_partitioner());
    for (FileOutcome& o : outcomes) {
        diags.merge(std::move(o.diags));
        if (o.written) result.written.push_back(*o.written);
        if (!o.ok) result.ok = false;
    }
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
    // A shader sees and may change every buffer: the file statements since the last one are
    // written before it runs.
    std::vector<const ResolvedStatement*> stretch;
    for (const ResolvedStatement& rs : statements) {
        if (rs.statement.kind == StatementKind::kShader) {
            if (!settings.output_shaders || !rs.call) continue;  // `output off`
            write_stretch(stretch, buffers, settings, diags, result);
            stretch.clear();
            if (!held) hold();
            held = true;
            if (!run_shader(rs, buffers, settings, diags)) result.ok = false;
            hold();
            continue;
        }
        if (rs.statement.kind == StatementKind::kFile) stretch.push_back(&rs);
    }
    write_stretch(stretch, buffers, settings, diags, result);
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
