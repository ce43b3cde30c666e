// Session: parse, validate, plan, render and output every `render` statement of a scene.
#include "renderer/session.h"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <span>

#include "framebuffers/tile_pixels.h"
#include "output/executor.h"
#include "output/fault_point.h"
#include "output/plan_builder.h"
#include "output/shader_call.h"
#include "output/shader_registry.h"
#include "output/validate.h"
#include "renderer/camera_model.h"
#include "renderer/camera_outputs.h"
#include "renderer/confine.h"
#include "renderer/mi/parser.h"
#include "renderer/ray_tracer.h"
#include "renderer/tile_exchange.h"
#include "renderer/world.h"

namespace fbtrace::render {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// One frame, validated and planned, ready to render.
struct PreparedFrame {
    std::size_t render_index = 0;
    World world;
    std::vector<output::ResolvedStatement> statements;
    fb::Plan plan;
    int width = 0;
    int height = 0;
    SamplerSettings sampler;
    fb::UserBufferDecls user;  // the options' user buffers and those framebuffer blocks take
    std::size_t skipped = 0;   // shader statements skipped (unknown or unloadable shaders)
};

fb::PixelRect scaled_window(const Camera& c, int w, int h) {
    if (!c.has_window) return {0, 0, w, h};
    auto sx = [&](int v) { return static_cast<int>(static_cast<long long>(v) * w / c.width); };
    auto sy = [&](int v) { return static_cast<int>(static_cast<long long>(v) * h / c.height); };
    fb::PixelRect r{std::clamp(sx(c.window[0]), 0, w), std::clamp(sy(c.window[1]), 0, h),
                    std::clamp(sx(c.window[2]), 0, w), std::clamp(sy(c.window[3]), 0, h)};
    if (r.empty()) r = {0, 0, 0, 0};
    return r;
}

// What a frame's buffers and its threads' sample blocks take, estimated before allocating.
struct FrameMemory {
    std::uint64_t bytes = 0;
    std::size_t planes = 0;
    int threads = 0;
};

FrameMemory frame_memory(const PreparedFrame& f, int threads) {
    FrameMemory m;
    m.threads = threads > 0 ? threads : tbb::this_task_arena::max_concurrency();
    m.bytes = fb::FrameBufferSet::planned_bytes(f.plan, f.width, f.height, &m.planes);
    // A tile's samples at the densest level, over its pixels and the border the sparsest
    // lattice and the filter reach; tiles are halved from level 3 (FrameRenderer::render).
    const SamplerSettings& s = f.sampler;
    const int tile = s.max_level >= 3 ? std::max(8, s.tile_size / 2) : s.tile_size;
    const int spacing = s.min_level < 0 ? 1 << -s.min_level : 1;
    const std::uint64_t extent =
        static_cast<std::uint64_t>(tile) + 4 * static_cast<std::uint64_t>(spacing) +
        2 * static_cast<std::uint64_t>(
                std::ceil(std::max(f.plan.filter.width, f.plan.filter.height)));
    // The border stops at the image's edges.
    const std::uint64_t extent_x = std::min<std::uint64_t>(extent, f.width);
    const std::uint64_t extent_y = std::min<std::uint64_t>(extent, f.height);
    const std::uint64_t per_pixel = std::uint64_t(1) << (2 * std::clamp(s.max_level, 0, 16));
    m.bytes += static_cast<std::uint64_t>(m.threads) * extent_x * extent_y * per_pixel *
               fb::SampleBlock::bytes_per_sample(f.plan.channels(), f.plan);
    return m;
}

// The frame's memory against the limit; false (reported at the resolution) if it exceeds it.
bool fits_in_memory(const PreparedFrame& f, const Camera& cam, const SessionOptions& options,
                    Diagnostics& diags) {
    const FrameMemory m = frame_memory(f, options.threads);
    const Limits& limits = options.limits;
    if (m.bytes <= limits.memory) return true;
    const std::string size = std::to_string(f.width) + " x " + std::to_string(f.height);
    const std::string needs =
        "the frame needs " + readable_bytes(m.bytes) + " for " + size + " pixels of " +
        std::to_string(m.planes) + (m.planes == 1 ? " buffer" : " buffers") + " and " +
        std::to_string(m.threads) + (m.threads == 1 ? " thread's" : " threads'") +
        " sample blocks, more than the " + readable_bytes(limits.memory) + " available (" +
        limits.memory_source + "); lower the resolution" +
        (f.sampler.max_level > 0 ? " or the samples" : "") + ", or pass --max-memory";
    if (options.resolution)
        diags.error({}, "--resolution " + std::to_string(f.width) + " " + std::to_string(f.height) +
                            ": " + needs);
    else
        diags.error(cam.resolution_loc.file.empty() ? cam.loc : cam.resolution_loc, needs);
    return false;
}

// --safe: every file statement's file in the output folder, written by its name without `..`
// (docs/security.md). False after reporting each one that is not.
bool confine_outputs(std::vector<output::ResolvedStatement>& statements,
                     const std::filesystem::path& outdir, Diagnostics& diags) {
    bool ok = true;
    for (output::ResolvedStatement& rs : statements) {
        output::OutputStatement& st = rs.statement;
        if (st.kind != output::StatementKind::kFile) continue;
        std::string problem;
        if (std::optional<std::string> name = confined_output(st.file, outdir, problem)) {
            st.file = *name;
            continue;
        }
        diags.error(st.loc, "--safe: output file \"" + st.file + "\" " + problem +
                                " (the output folder: " +
                                (outdir.empty() ? "the current folder" : outdir.string()) + ")");
        ok = false;
    }
    return ok;
}

// The names of the Cryptomatte layers the plan has, in the order of the ids the renderer
// records: instance i is id i + 1, material m is m + 1 (the default material: "default").
void name_crypto_ids(const World& world, fb::Plan& plan) {
    // Deep samples carry the instance's Cryptomatte id too.
    if (plan.planned(fb::BufferId::kCryptoObject) || plan.planned(fb::BufferId::kDeep))
        for (const WorldInstance& inst : world.instances)
            plan.crypto[0].add(inst.name);
    if (plan.planned(fb::BufferId::kCryptoMaterial)) {
        const std::vector<Material>& named = world.scene->materials;
        for (std::size_t m = 0; m < world.materials.size(); ++m)
            plan.crypto[1].add(m < named.size() ? named[m].name : std::string("default"));
    }
    if (plan.planned(fb::BufferId::kCryptoLabel)) {
        std::vector<std::uint32_t> labels;
        for (const WorldInstance& inst : world.instances)
            if (inst.label != 0) labels.push_back(inst.label);
        std::sort(labels.begin(), labels.end());
        labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
        for (const std::uint32_t label : labels)
            plan.crypto[2].add(fb::label_name(label));
    }
}

std::optional<PreparedFrame> prepare(const SceneDesc& scene, std::size_t index,
                                     const output::ShaderRegistry& shaders,
                                     const SessionOptions& options, Diagnostics& diags) {
    const RenderStatement& rs = scene.renders[index];
    auto world = World::build(scene, rs, diags, options.limits);
    if (!world) return std::nullopt;
    PreparedFrame f;
    f.render_index = index;
    const Options& opt = *world->options;
    const Camera& cam = *world->camera.desc;
    f.width = options.resolution ? options.resolution->first : cam.width;
    f.height = options.resolution ? options.resolution->second : cam.height;
    const bool size_ok = f.width > 0 && f.height > 0;
    if (!size_ok) diags.error(cam.resolution_loc, "resolution must be positive");
    // The size is known here, so statements whose format cannot hold it fail before rendering.
    f.user = opt.user_buffers;
    const std::vector<output::OutputStatement> statements =
        camera_statements(scene, cam, f.user, diags);
    const bool valid =
        output::validate_statements(statements, f.user, f.width, f.height, diags, f.statements);
    const std::size_t before = f.statements.size();
    if (!output::resolve_shader_calls(f.statements, shaders, f.user, options.strict, diags) ||
        !valid || !size_ok)
        return std::nullopt;
    if (options.safe && !confine_outputs(f.statements, options.outdir, diags)) return std::nullopt;
    f.skipped = before - f.statements.size();
    f.plan = output::build_plan(f.statements, f.user, options.filter.value_or(opt.filter));
    name_crypto_ids(*world, f.plan);

    SamplerSettings& s = f.sampler;
    s.min_level = options.samples ? options.samples->first : opt.samples_min;
    s.max_level = options.samples ? options.samples->second : opt.samples_max;
    s.contrast = options.contrast.value_or(opt.contrast);
    s.refine_on_labels =
        f.plan.planned(fb::BufferId::kTag) || f.plan.planned(fb::BufferId::kCoverage);
    s.pattern = pattern_for(
        {opt.jitter, opt.motion, opt.shutter_delay, opt.shutter_close, opt.samplelock, cam.frame});
    s.window = scaled_window(cam, f.width, f.height);
    if (!fits_in_memory(f, cam, options, diags)) return std::nullopt;
    world->camera.width = f.width;
    world->camera.height = f.height;
    f.world = std::move(*world);
    return f;
}

// The folder a `link` statement's relative path starts from: that of the file holding it.
std::filesystem::path link_folder(const Link& link, const std::filesystem::path& scene) {
    return (link.loc.file.empty() ? scene : std::filesystem::path(link.loc.file)).parent_path();
}

// A parsed scene and its frames, ready to render.
struct Prepared {
    std::unique_ptr<SceneDesc> scene;                 // frames point into it: it must not move
    std::unique_ptr<output::ShaderRegistry> shaders;  // frames' shader calls point into it
    std::vector<PreparedFrame> frames;
};

// Validates and prepares every frame of a parsed scene; nullopt after reporting if anything
// is wrong.
std::optional<Prepared> prepare_frames(std::optional<SceneDesc> scene,
                                       const std::filesystem::path& path,
                                       const SessionOptions& options, Diagnostics& diags) {
    if (!scene) return std::nullopt;
    if (scene->renders.empty()) {
        diags.error({path.string(), 0, 0}, "the scene has no render statement");
        return std::nullopt;
    }
    Prepared p;
    p.scene = std::make_unique<SceneDesc>(std::move(*scene));
    p.shaders = std::make_unique<output::ShaderRegistry>();
    const output::LinkPolicy policy{options.safe, options.strict};
    for (const Link& link : p.scene->links)
        p.shaders->link(link.path, link_folder(link, path), link.loc, policy, diags);
    // Validate every frame before rendering any, so all errors come together.
    bool ok = true;
    for (std::size_t i = 0; i < p.scene->renders.size(); ++i) {
        auto f = prepare(*p.scene, i, *p.shaders, options, diags);
        if (!f) {
            ok = false;
            continue;
        }
        p.frames.push_back(std::move(*f));
    }
    if (!ok || diags.has_errors()) return std::nullopt;
    // Vertex data no frame reads is freed before the BVH builds.
    MeshNeeds needs;
    for (const PreparedFrame& f : p.frames)
        needs |= RayTracer::mesh_needs(f.world, f.plan);
    for (Object& object : p.scene->objects)
        drop_unused_vertex_data(object.mesh, needs);
    return p;
}

// What the parser takes from the run's options.
mi::ParseOptions parse_options(const SessionOptions& options) {
    mi::ParseOptions po;
    po.include_path = options.include_path;
    po.limits = options.limits;
    po.confine = options.safe;
    return po;
}

// Parses and prepares every frame, timing both into `report` (if given).
std::optional<Prepared> parse_and_prepare(const std::filesystem::path& path,
                                          const SessionOptions& options, Diagnostics& diags,
                                          SessionReport* report) {
    const auto start = Clock::now();
    auto scene = mi::parse_scene_file(path, parse_options(options), diags);
    if (report) report->parse_seconds = seconds_since(start);
    const auto prepare_start = Clock::now();
    std::optional<Prepared> prepared = prepare_frames(std::move(scene), path, options, diags);
    // Every folder a file goes to exists and takes files before anything renders (on the rank
    // that writes them, in a distributed run).
    bool ok = prepared.has_value();
    if (prepared && (!options.exchange || options.exchange->rank() == 0))
        for (const PreparedFrame& f : prepared->frames)
            ok = output::prepare_folders(f.statements, options.outdir, diags) && ok;
    if (report) report->prepare_seconds = seconds_since(prepare_start);
    if (!ok) return std::nullopt;
    return prepared;
}
// The camera as output shaders see it (output/fbtrace_shader.h).
FbCamera shader_camera(const WorldCamera& camera, int width, int height) {
    FbCamera c{};
    const glm::dmat4 inverse = glm::inverse(camera.world_from_camera);
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) {
            c.world_from_camera[col * 4 + row] = camera.world_from_camera[col][row];
            c.camera_from_world[col * 4 + row] = inverse[col][row];
        }
    const Camera& d = *camera.desc;
    c.focal = d.focal;
    c.aperture = d.aperture;
    c.aspect = d.aspect;
    // As the renderer's CameraModel: offsets scale with a --resolution override.
    c.offset_x = d.offset_x * width / d.width;
    c.offset_y = d.offset_y * height / d.height;
    c.orthographic = d.orthographic ? 1 : 0;
    c.width = width;
    c.height = height;
    return c;
}

std::unique_ptr<tbb::global_control> thread_limit(int threads) {
    if (threads <= 0) return nullptr;
    return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                 static_cast<std::size_t>(threads));
}

// A frame's tiles as the ranks of a distributed run share them (renderer/tile_exchange.h).
// pack() leads with the batch's sample and ray counts, so that rank 0's report counts every
// rank's work.
class FrameWork final : public TileWork {
  public:
    FrameWork(const FrameRenderer& renderer, fb::FrameBufferSet& buffers,
              std::function<void(int, int)> progress)
        : renderer_(renderer),
          buffers_(buffers),
          tiles_(renderer.tiles()),
          progress_(std::move(progress)) {}

    std::size_t tiles() const override { return tiles_.size(); }

    void render(TileBatch b) override {
        last_ = renderer_.render_tiles(batch(b), buffers_, [&](int, int) {
            output::fault_point(output::FaultStage::kTile);
            count_done();
        });
        add(last_);
    }

    std::size_t packed_size(TileBatch b) const override {
        return kCounts * 8 + fb::packed_tile_bytes(buffers_, batch(b));
    }

    void pack(TileBatch b, std::vector<std::uint8_t>& out) const override {
        const std::size_t at = out.size();
        out.resize(at + packed_size(b));
        const std::uint64_t counts[kCounts] = {last_.samples, last_.final_samples,
                                               last_.rays.primary, last_.rays.shadow};
        std::memcpy(out.data() + at, counts, sizeof counts);
        fb::pack_tiles(buffers_, batch(b), out.data() + at + kCounts * 8);
    }

    bool unpack(TileBatch b, const std::uint8_t* bytes, std::size_t size) override {
        if (b.empty() || b.end > tiles_.size() || size != packed_size(b)) return false;
        std::uint64_t counts[kCounts];
        std::memcpy(counts, bytes, sizeof counts);
        FrameStats remote;
        remote.samples = counts[0];
        remote.final_samples = counts[1];
        remote.rays.primary = counts[2];
        remote.rays.shadow = counts[3];
        add(remote);
        fb::unpack_tiles(buffers_, batch(b), bytes + kCounts * 8);
        for (std::size_t i = b.begin; i < b.end; ++i)
            count_done();
        return true;
    }

    /// Every batch's counts and times; seconds is left to the caller.
    FrameStats stats() const {
        const std::lock_guard<std::mutex> lock(mutex_);
        FrameStats s = stats_;
        s.tiles = static_cast<int>(tiles_.size());
        return s;
    }

  private:
    static constexpr std::size_t kCounts = 4;

    std::span<const fb::PixelRect> batch(TileBatch b) const {
        return std::span<const fb::PixelRect>(tiles_).subspan(b.begin, b.end - b.begin);
    }
    void count_done() {
        const int d = ++done_;
        if (progress_) progress_(d, static_cast<int>(tiles_.size()));
    }
    // Local batches on the rendering thread, remote ones on the exchange's.
    void add(const FrameStats& s) {
        const std::lock_guard<std::mutex> lock(mutex_);
        stats_.merge(s);
    }

    const FrameRenderer& renderer_;
    fb::FrameBufferSet& buffers_;
    const std::vector<fb::PixelRect> tiles_;
    const std::function<void(int, int)> progress_;
    std::atomic<int> done_{0};
    FrameStats last_;  // of the last batch this rank rendered
    mutable std::mutex mutex_;
    FrameStats stats_;
};

// The first error of `diags`, as it prints.
std::string first_error(const Diagnostics& diags) {
    for (const Diagnostic& d : diags.entries())
        if (d.severity == Severity::kError) return to_string(d);
    return "";
}

// Distributed runs: every rank's outcome at this point; rank 0 reports the other ranks'
// failures (once each, and not again when rank 0 failed the same way). The worst exit code.
ExitCode agree(const SessionOptions& options, ExitCode code, Diagnostics& diags) {
    TileExchange* ex = options.exchange;
    if (!ex) return code;
    const std::string mine = first_error(diags);
    std::vector<std::string> failures;
    const int worst = ex->agree(static_cast<int>(code), mine, failures);
    for (const std::string& f : failures) {
        const std::size_t colon = f.find(": ");
        if (!mine.empty() && colon != std::string::npos && f.compare(colon + 2, f.npos, mine) == 0)
            continue;
        diags.error({}, f);
    }
    return static_cast<ExitCode>(worst);
}

// run_session's work, without its last resort.
// The samples file's header of a frame: its plan, its file statements and the window kept.
fb::SampleFrameInfo sample_frame_info(const Prepared& prepared, const PreparedFrame& f,
                                      const FrameRenderer& renderer,
                                      const std::optional<fb::PixelRect>& window) {
    fb::SampleFrameInfo info;
    info.name = prepared.scene->renders[f.render_index].camera_instance;
    info.width = f.width;
    info.height = f.height;
    const fb::PixelRect whole{0, 0, f.width, f.height};
    const fb::PixelRect w = window.value_or(whole);
    info.window = {std::clamp(w.x0, 0, f.width), std::clamp(w.y0, 0, f.height),
                   std::clamp(w.x1, 0, f.width), std::clamp(w.y1, 0, f.height)};
    if (info.window.empty()) info.window = {0, 0, 0, 0};
    info.pad = renderer.pad();
    info.min_level = renderer.settings().min_level;
    info.max_level = renderer.settings().max_level;
    info.plan = f.plan;
    for (const output::ResolvedStatement& rs : f.statements) {
        if (rs.statement.kind != output::StatementKind::kFile) continue;
        fb::SampleFileStatement s;
        for (const output::TypeItem& item : rs.items) {
            if (!s.types.empty()) s.types += ",";
            s.types += item.mode == fb::Interp::kInterpolate ? "+" : "-";
            s.types += std::string(fb::buffer_name(item.buffer)) + "=" +
                       std::string(fb::data_type(item.type).name);
        }
        s.format = rs.statement.format;
        s.file = rs.statement.file;
        info.statements.push_back(std::move(s));
    }
    return info;
}

ExitCode run_frames(const std::filesystem::path& scene_path, const SessionOptions& options,
                    Diagnostics& diags, SessionReport* report) {
    const auto run_start = Clock::now();
    const auto limit = thread_limit(options.threads);
    TileExchange* const exchange = options.exchange;
    // (The rank is asked only after the parse: MPI starts while the scene is read.)
    auto prepared = parse_and_prepare(scene_path, options, diags, report);
    if (report) report->total_seconds = seconds_since(run_start);
    ExitCode code = agree(options, prepared ? ExitCode::kOk : ExitCode::kBadInput, diags);
    if (code != ExitCode::kOk) return code;
    if (options.keep_samples && !options.keep_samples->write(fb::encode_file_header())) {
        diags.error({scene_path.string()}, "the samples file cannot be written");
        return ExitCode::kFailed;
    }

    for (std::size_t fi = 0; fi < prepared->frames.size(); ++fi) {
        PreparedFrame& f = prepared->frames[fi];
        const auto build_start = Clock::now();
        auto tracer = RayTracer::create(f.world, f.plan, diags);
        const ExitCode built = agree(options, tracer ? ExitCode::kOk : ExitCode::kFailed, diags);
        if (built != ExitCode::kOk) return built;
        const double build_seconds = seconds_since(build_start);
        const CameraModel camera(f.world.camera, f.width, f.height);
        FrameRenderer renderer(*tracer, camera, f.plan, f.sampler);
        fb::FrameBufferSet buffers(f.plan, f.width, f.height);
        const int frame = static_cast<int>(fi);
        const auto progress = [&](int done, int total) {
            if (options.progress) options.progress(frame, done, total);
        };
        FrameStats stats;
        if (!exchange) {
            fb::SampleFrameInfo kept;
            SampleRecording recording;
            if (options.keep_samples) {
                kept = sample_frame_info(*prepared, f, renderer, options.keep_window);
                recording = {options.keep_samples, &kept};
                if (kept.window.empty())
                    diags.warning({scene_path.string()},
                                  "--keep-samples-window holds no pixel of frame \"" + kept.name +
                                      "\": the samples file has none of its samples");
                if (!options.keep_samples->write(fb::encode_frame_header(kept)))
                    recording.failed = true;
                renderer.record_samples(&recording);
            }
            stats = renderer.render(buffers, [&](int done, int total) {
                output::fault_point(output::FaultStage::kTile);
                progress(done, total);
            });
            if (options.keep_samples &&
                (recording.failed || !options.keep_samples->write(fb::encode_frame_end(
                                         recording.tiles, recording.samples)))) {
                diags.error({scene_path.string()},
                            "the samples file cannot be written (frame \"" + kept.name + "\")");
                return ExitCode::kFailed;
            }
        } else {
            const auto render_start = Clock::now();
            FrameWork work(renderer, buffers, progress);
            const bool whole = exchange->distribute(work);
            stats = work.stats();
            stats.seconds = seconds_since(render_start);
            if (!whole) diags.error({scene_path.string()}, "a rank sent tiles that do not fit");
            const ExitCode rendered =
                agree(options, whole ? ExitCode::kOk : ExitCode::kFailed, diags);
            if (rendered != ExitCode::kOk) return rendered;
        }
        if (exchange && exchange->rank() != 0) continue;

        output::ExecuteSettings exec;
        exec.outdir = options.outdir;
        exec.convert = f.world.options->convert;
        exec.output_shaders = f.world.options->output_shaders;
        exec.user = f.user;
        exec.camera = shader_camera(f.world.camera, f.width, f.height);
        exec.frame = f.world.camera.desc->frame;
        exec.crypto = &f.plan.crypto;
        const auto output_start = Clock::now();
        const output::ExecuteResult result = output::execute(f.statements, buffers, exec, diags);
        const double output_seconds = seconds_since(output_start);
        if (!result.ok) code = ExitCode::kFailed;

        if (report) {
            FrameReport fr;
            fr.camera_instance = prepared->scene->renders[f.render_index].camera_instance;
            fr.width = f.width;
            fr.height = f.height;
            fr.stats = stats;
            fr.build_seconds = build_seconds;
            fr.output_seconds = output_seconds;
            fr.written = result.written;
            fr.skipped_statements = f.skipped;
            fr.plan = f.plan;
            if (options.measure_raw_embree)
                fr.raw_primary_rays_per_second = tracer->raw_primary_rays_per_second(
                    camera, std::max(1, 1 << (2 * std::max(0, f.sampler.max_level))));
            if (options.keep_buffers) fr.buffers = std::move(buffers);
            report->frames.push_back(std::move(fr));
        }
    }
    if (report) report->total_seconds = seconds_since(run_start);
    return code;
}

}  // namespace

ExitCode run_session(const std::filesystem::path& scene_path, const SessionOptions& options,
                     Diagnostics& diags, SessionReport* report) {
    // The memory check before each frame covers its buffers; what it cannot foresee (a huge
    // mesh, the BVH, the output stage) still ends in a message rather than an abort. Files
    // are written by temp-then-rename, so none is left half-written.
    try {
        return run_frames(scene_path, options, diags, report);
    } catch (const std::bad_alloc&) {
        diags.error({scene_path.string()},
                    "out of memory (the limit checked before each frame is " +
                        readable_bytes(options.limits.memory) + ", " +
                        options.limits.memory_source +
                        "); lower the resolution or the samples, or pass a lower --max-memory");
        // The other ranks of a distributed run wait for this one where it left off.
        if (options.exchange) options.exchange->fail_alone();
        return ExitCode::kFailed;
    }
}

bool check_scene_text(std::string_view text, const std::string& name,
                      const std::filesystem::path& base_dir, const mi::ParseOptions& parse,
                      const SessionOptions& options, Diagnostics& diags) {
    auto scene = mi::parse_scene_text(text, name, base_dir, parse, diags);
    return prepare_frames(std::move(scene), base_dir / name, options, diags).has_value();
}

std::string shader_table(const std::filesystem::path* scene, const SessionOptions& options,
                         Diagnostics& diags) {
    output::ShaderRegistry registry;
    if (scene) {
        auto desc = mi::parse_scene_file(*scene, parse_options(options), diags);
        if (desc) {
            const output::LinkPolicy policy{options.safe, options.strict};
            for (const Link& link : desc->links)
                registry.link(link.path, link_folder(link, *scene), link.loc, policy, diags);
        }
    }
    return registry.table();
}

std::vector<std::uint32_t> sample_counts_for_scene(const std::filesystem::path& scene,
                                                   const SessionOptions& options,
                                                   Diagnostics& diags, std::size_t frame) {
    const auto limit = thread_limit(options.threads);
    auto prepared = parse_and_prepare(scene, options, diags, nullptr);
    if (!prepared || frame >= prepared->frames.size()) return {};
    PreparedFrame& f = prepared->frames[frame];
    auto tracer = RayTracer::create(f.world, f.plan, diags);
    if (!tracer) return {};
    const CameraModel camera(f.world.camera, f.width, f.height);
    const FrameRenderer renderer(*tracer, camera, f.plan, f.sampler);
    return renderer.sample_counts();
}

}  // namespace fbtrace::render
