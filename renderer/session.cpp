// Session: parse, validate, plan, render and output every `render` statement of a scene.
#include "renderer/session.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>

#include "output/executor.h"
#include "output/plan_builder.h"
#include "output/validate.h"
#include "renderer/camera_model.h"
#include "renderer/mi/parser.h"
#include "renderer/ray_tracer.h"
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

// Builds the world, validates the outputs and makes the plan of one render statement.
std::optional<PreparedFrame> prepare(const SceneDesc& scene, std::size_t index,
                                     const SessionOptions& options, Diagnostics& diags) {
    const RenderStatement& rs = scene.renders[index];
    auto world = World::build(scene, rs, diags);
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
    if (!output::validate_statements(cam.outputs, opt.user_buffers, f.width, f.height, diags,
                                     f.statements) ||
        !size_ok)
        return std::nullopt;
    f.plan =
        output::build_plan(f.statements, opt.user_buffers, options.filter.value_or(opt.filter));

    SamplerSettings& s = f.sampler;
    s.min_level = options.samples ? options.samples->first : opt.samples_min;
    s.max_level = options.samples ? options.samples->second : opt.samples_max;
    s.contrast = options.contrast.value_or(opt.contrast);
    s.refine_on_labels =
        f.plan.planned(fb::BufferId::kTag) || f.plan.planned(fb::BufferId::kCoverage);
    s.pattern.jitter = opt.jitter;
    if (opt.motion && opt.shutter_close > opt.shutter_delay) {
        s.pattern.shutter_open = opt.shutter_delay;
        s.pattern.shutter_close = opt.shutter_close;
    } else {
        s.pattern.shutter_open = s.pattern.shutter_close = opt.motion ? opt.shutter_delay : 0.0f;
    }
    s.pattern.frame_seed = opt.samplelock ? 0u : static_cast<std::uint32_t>(cam.frame);
    s.window = scaled_window(cam, f.width, f.height);
    world->camera.width = f.width;
    world->camera.height = f.height;
    f.world = std::move(*world);
    return f;
}

// Parses and prepares every frame; nullopt after reporting if anything is wrong.
struct Prepared {
    std::unique_ptr<SceneDesc> scene;  // frames point into it: it must not move
    std::vector<PreparedFrame> frames;
};

std::optional<Prepared> parse_and_prepare(const std::filesystem::path& path,
                                          const SessionOptions& options, Diagnostics& diags,
                                          double* parse_seconds) {
    const auto start = Clock::now();
    mi::ParseOptions po;
    po.include_path = options.include_path;
    auto scene = mi::parse_scene_file(path, po, diags);
    if (parse_seconds) *parse_seconds = seconds_since(start);
    if (!scene) return std::nullopt;
    if (scene->renders.empty()) {
        diags.error({path.string(), 0, 0}, "the scene has no render statement");
        return std::nullopt;
    }
    for (const Link& link : scene->links) {
        if (options.safe)
            diags.warn_once("link refused", link.loc,
                            "--safe: library \"" + link.path + "\" not loaded");
        else
            diags.warn_once("link", link.loc,
                            "library \"" + link.path +
                                "\" not loaded: this version runs no native output shaders");
    }
    Prepared p;
    p.scene = std::make_unique<SceneDesc>(std::move(*scene));
    // Validate every frame before rendering any, so all errors come together.
    bool ok = true;
    for (std::size_t i = 0; i < p.scene->renders.size(); ++i) {
        auto f = prepare(*p.scene, i, options, diags);
        if (!f) {
            ok = false;
            continue;
        }
        p.frames.push_back(std::move(*f));
    }
    if (!ok || diags.has_errors()) return std::nullopt;
    return p;
}

std::unique_ptr<tbb::global_control> thread_limit(int threads) {
    if (threads <= 0) return nullptr;
    return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                 static_cast<std::size_t>(threads));
}

}  // namespace

ExitCode run_session(const std::filesystem::path& scene_path, const SessionOptions& options,
                     Diagnostics& diags, SessionReport* report) {
    const auto limit = thread_limit(options.threads);
    double parse_seconds = 0;
    auto prepared = parse_and_prepare(scene_path, options, diags, &parse_seconds);
    if (report) report->parse_seconds = parse_seconds;
    if (!prepared) return ExitCode::kBadInput;

    ExitCode code = ExitCode::kOk;
    for (std::size_t fi = 0; fi < prepared->frames.size(); ++fi) {
        PreparedFrame& f = prepared->frames[fi];
        const auto build_start = Clock::now();
        auto tracer = RayTracer::create(f.world, f.plan, diags);
        if (!tracer) return ExitCode::kFailed;
        const double build_seconds = seconds_since(build_start);
        const CameraModel camera(f.world.camera, f.width, f.height);
        const FrameRenderer renderer(*tracer, camera, f.plan, f.sampler);
        fb::FrameBufferSet buffers(f.plan, f.width, f.height);
        const int frame = static_cast<int>(fi);
        const FrameStats stats = renderer.render(buffers, [&](int done, int total) {
            if (options.progress) options.progress(frame, done, total);
        });

        output::ExecuteSettings exec;
        exec.outdir = options.outdir;
        exec.convert = f.world.options->convert;
        exec.output_shaders = f.world.options->output_shaders;
        const output::ExecuteResult result = output::execute(f.statements, buffers, exec, diags);
        if (!result.ok) code = ExitCode::kFailed;

        if (report) {
            FrameReport fr;
            fr.camera_instance = prepared->scene->renders[f.render_index].camera_instance;
            fr.width = f.width;
            fr.height = f.height;
            fr.stats = stats;
            fr.build_seconds = build_seconds;
            fr.written = result.written;
            fr.plan = f.plan;
            if (options.measure_raw_embree)
                fr.raw_primary_rays_per_second = tracer->raw_primary_rays_per_second(
                    camera, std::max(1, 1 << (2 * std::max(0, f.sampler.max_level))));
            if (options.keep_buffers) fr.buffers = std::move(buffers);
            report->frames.push_back(std::move(fr));
        }
    }
    return code;
}

std::vector<std::uint32_t> sample_counts_for_scene(const std::filesystem::path& scene,
                                                   const SessionOptions& options,
                                                   Diagnostics& diags) {
    const auto limit = thread_limit(options.threads);
    auto prepared = parse_and_prepare(scene, options, diags, nullptr);
    if (!prepared || prepared->frames.empty()) return {};
    PreparedFrame& f = prepared->frames.front();
    auto tracer = RayTracer::create(f.world, f.plan, diags);
    if (!tracer) return {};
    const CameraModel camera(f.world.camera, f.width, f.height);
    const FrameRenderer renderer(*tracer, camera, f.plan, f.sampler);
    return renderer.sample_counts();
}

}  // namespace fbtrace::render
