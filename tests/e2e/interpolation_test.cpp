// End-to-end: scenes/interpolation.mi writes exactly the edge-pixel values that
// docs/interpolation.md states, and each value follows its mode's rule (SPEC.md §1) given the
// samples that fell in the pixel. FBTRACE_PRINT_SAMPLES=1 prints those samples (the doc's
// "Samples:" lines come from it).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "output/formats/format.h"
#include "output/plan_builder.h"
#include "output/validate.h"
#include "renderer/camera_model.h"
#include "renderer/mi/parser.h"
#include "renderer/ray_tracer.h"
#include "renderer/sampler.h"
#include "renderer/session.h"
#include "renderer/world.h"
#include "tests/support/test_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;

fs::path scene_path() {
    return test::source_dir() / "scenes/interpolation.mi";
}

// The render statements of the scene, in order (docs/interpolation.md "The scene").
constexpr std::size_t kFullFrame = 0;
constexpr std::size_t kCoarseFrame = 2;

// One row of the doc's value tables: `| x y | `file` | v0 [v1 …] | why |`.
struct DocValue {
    int x = 0, y = 0;
    std::string file;
    std::vector<double> values;
};

std::vector<DocValue> doc_values() {
    std::istringstream doc(test::read_text(test::source_dir() / "docs/interpolation.md"));
    const std::regex row(
        R"(^\| *([0-9]+) ([0-9]+) *\| *`([a-z_]+\.[a-z]+)` *\| *([-0-9.e ]+?) *\|)");
    std::vector<DocValue> rows;
    std::string line;
    while (std::getline(doc, line)) {
        std::smatch m;
        if (!std::regex_search(line, m, row)) continue;
        DocValue v;
        v.x = std::stoi(m[1]);
        v.y = std::stoi(m[2]);
        v.file = m[3];
        std::istringstream nums(m[4]);
        double d;
        while (nums >> d)
            v.values.push_back(d);
        rows.push_back(v);
    }
    return rows;
}

// The files of one render, read back with the registry's readers.
class Files {
  public:
    explicit Files(const fs::path& dir) : dir_(dir) {}
    const fb::TypedImage* get(const std::string& name) {
        auto it = images_.find(name);
        if (it != images_.end()) return &it->second;
        const fs::path p = dir_ / name;
        if (!fs::exists(p)) return nullptr;
        const auto bytes = test::read_bytes(p);
        const output::FormatDesc* fmt = output::detect_format(bytes, p.string());
        if (fmt == nullptr || fmt->read == nullptr) return nullptr;
        std::string error;
        auto image = fmt->read(bytes, p.string(), error);
        EXPECT_TRUE(image) << error;
        if (!image) return nullptr;
        return &images_.emplace(name, std::move(*image)).first->second;
    }
    // Every component of pixel (x, y) as a double (labels exactly: they fit a double).
    std::vector<double> pixel(const std::string& name, int x, int y) {
        const fb::TypedImage* im = get(name);
        std::vector<double> v;
        if (im == nullptr) return v;
        const bool integer = im->component() != fb::ComponentType::kFloat;
        for (int c = 0; c < im->components(); ++c)
            v.push_back(integer ? static_cast<double>(im->uint_at(x, y, c))
                                : static_cast<double>(im->float_at(x, y, c)));
        return v;
    }

  private:
    fs::path dir_;
    std::map<std::string, fb::TypedImage> images_;
};

// What one camera sample saw.
struct Sample {
    glm::vec4 rgba;
    float z;
    glm::vec3 n, m;
    std::uint32_t tag;
};

// The full frame's scene, world and tracer: the samples of a pixel, traced at the positions
// the sampler gives them (jitter 0, one level), in the sampler's order.
class FullFrame {
  public:
    FullFrame() {
        Diagnostics diags;
        auto parsed = mi::parse_scene_file(scene_path(), {}, diags);
        EXPECT_TRUE(parsed) << diags.format();
        if (!parsed) return;
        scene_ = std::make_unique<render::SceneDesc>(std::move(*parsed));
        world_ = render::World::build(*scene_, scene_->renders.at(kFullFrame), diags);
        EXPECT_TRUE(world_) << diags.format();
        if (!world_) return;
        const render::Options& opt = *world_->options;
        // Each pixel holds exactly the 4^k samples of one level only when min = max.
        EXPECT_EQ(opt.samples_min, opt.samples_max);
        EXPECT_EQ(opt.jitter, 0.0f);
        EXPECT_EQ(opt.filter.kind, fb::FilterKind::kBox);
        EXPECT_EQ(opt.filter.width, 1.0f);
        level_ = opt.samples_max;
        pattern_.shutter_open = pattern_.shutter_close = opt.shutter_delay;
        std::vector<output::ResolvedStatement> statements;
        EXPECT_TRUE(output::validate_statements(world_->camera.desc->outputs, opt.user_buffers,
                                                world_->camera.width, world_->camera.height, diags,
                                                statements))
            << diags.format();
        plan_ = output::build_plan(statements, opt.user_buffers, opt.filter);
        tracer_ = render::RayTracer::create(*world_, plan_, diags);
        EXPECT_TRUE(tracer_) << diags.format();
        camera_ = std::make_unique<render::CameraModel>(world_->camera, world_->camera.width,
                                                        world_->camera.height);
    }
    bool ok() const { return tracer_ != nullptr; }

    std::vector<Sample> samples(int px, int py) const {
        const int n = 1 << (2 * level_);
        fb::SampleBlock block;
        block.configure(plan_.channels(), plan_);
        block.append(static_cast<std::size_t>(n));
        std::vector<render::SampleRequest> requests;
        for (int i = 0; i < n; ++i) {
            const render::SamplePosition p = render::sample_position(px, py, level_, i, pattern_);
            requests.push_back({p.x, p.y, p.time, static_cast<std::uint32_t>(i)});
        }
        render::TraceCounters counters;
        tracer_->trace(requests.data(), requests.size(), *camera_, block, counters);
        std::vector<Sample> out;
        for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
            const float* c = block.rgba(i);
            const float* nn = block.n(i);
            const float* mm = block.m(i);
            out.push_back({glm::vec4(c[0], c[1], c[2], c[3]), block.z(i),
                           glm::vec3(nn[0], nn[1], nn[2]), glm::vec3(mm[0], mm[1], mm[2]),
                           block.tag(i)});
        }
        return out;
    }
    int level() const { return level_; }

  private:
    std::unique_ptr<render::SceneDesc> scene_;  // the world points into it
    std::optional<render::World> world_;
    fb::Plan plan_;
    std::unique_ptr<render::RayTracer> tracer_;
    std::unique_ptr<render::CameraModel> camera_;
    render::PatternParams pattern_;
    int level_ = 0;
};

bool null_vec(const glm::vec3& v) {
    return v.x == 0.0f && v.y == 0.0f && v.z == 0.0f;
}

// The mode rules of SPEC.md §1, written out independently of framebuffers/resolve.cpp.
struct Expected {
    std::map<std::string, std::vector<double>> by_file;  // file stem -> values
    std::uint32_t majority = 0;
};

std::vector<double> vec(const glm::dvec3& v) {
    return {v.x, v.y, v.z};
}

Expected expected_values(const std::vector<Sample>& s) {
    Expected e;
    const Sample& last = s.back();
    glm::dvec4 rgba_sum(0.0);
    double z_min = 0, z_sum = 0;
    int z_hits = 0;
    glm::dvec3 n_sum(0.0), m_sum(0.0), n_last(0.0);
    int m_count = 0;
    std::uint32_t tag_max = 0;
    std::map<std::uint32_t, std::pair<int, double>> labels;  // label -> (samples, depth sum)
    for (const Sample& x : s) {
        rgba_sum += glm::dvec4(x.rgba);
        if (x.z > 0) {
            z_min = z_hits == 0 ? x.z : std::min<double>(z_min, x.z);
            z_sum += x.z;
            ++z_hits;
        }
        if (!null_vec(x.n)) {
            n_sum += glm::dvec3(x.n);
            n_last = glm::dvec3(x.n);
        }
        if (!null_vec(x.m)) {
            m_sum += glm::dvec3(x.m);
            ++m_count;
        }
        tag_max = std::max(tag_max, x.tag);
        if (x.tag != 0) {
            labels[x.tag].first += 1;
            labels[x.tag].second += x.z;
        }
    }
    const double count = static_cast<double>(s.size());
    const glm::dvec4 rgba_avg = rgba_sum / count;
    e.by_file["rgba_minus"] = {last.rgba.r, last.rgba.g, last.rgba.b, last.rgba.a};
    e.by_file["rgba_plus"] = {rgba_avg.r, rgba_avg.g, rgba_avg.b, rgba_avg.a};
    e.by_file["z_minus"] = {z_min};
    e.by_file["z_plus"] = {z_hits ? z_sum / z_hits : 0.0};
    e.by_file["n_minus"] = vec(n_last);
    e.by_file["n_plus"] = vec(glm::length(n_sum) > 0 ? n_sum / glm::length(n_sum) : n_sum);
    e.by_file["m_minus"] = vec(glm::dvec3(last.m));
    e.by_file["m_plus"] = vec(m_count ? m_sum / static_cast<double>(m_count) : m_sum);
    e.by_file["tag_minus"] = {static_cast<double>(last.tag)};
    e.by_file["tag_plus"] = {static_cast<double>(tag_max)};

    // Coverage: the label with most samples; ties to the smaller mean depth, then label.
    int best_n = 0;
    double best_depth = 0;
    for (const auto& [label, nd] : labels) {
        const double mean = nd.second / nd.first;
        if (nd.first > best_n || (nd.first == best_n && mean < best_depth)) {
            e.majority = label;
            best_n = nd.first;
            best_depth = mean;
        }
    }
    e.by_file["coverage"] = {best_n / count};
    // With coverage the - buffers come from the majority object's samples only.
    std::vector<Sample> major;
    for (const Sample& x : s)
        if (x.tag == e.majority) major.push_back(x);
    if (!major.empty()) {
        double zmin = major.front().z;
        for (const Sample& x : major)
            zmin = std::min<double>(zmin, x.z);
        e.by_file["cov_z_minus"] = {zmin};
        e.by_file["cov_n_minus"] = vec(glm::dvec3(major.back().n));
        e.by_file["cov_m_minus"] = vec(glm::dvec3(major.back().m));
        e.by_file["cov_tag_minus"] = {static_cast<double>(e.majority)};
    }
    return e;
}

std::string stem(const std::string& file) {
    return file.substr(0, file.find('.'));
}

void expect_close(const std::vector<double>& actual, const std::vector<double>& expected,
                  double tolerance, const std::string& what) {
    ASSERT_EQ(actual.size(), expected.size()) << what;
    for (std::size_t c = 0; c < actual.size(); ++c)
        EXPECT_NEAR(actual[c], expected[c], tolerance * std::max(1.0, std::fabs(expected[c])))
            << what << " component " << c;
}

// The sampled pixel nearest to (px, py) by centre distance; ties: lower row, then lower
// column (SPEC.md §1, padding of unsampled pixels).
std::pair<int, int> nearest_sampled(const std::vector<std::uint32_t>& counts, int w, int h, int px,
                                    int py) {
    int nx = -1, ny = -1;
    long best = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const long d = long(x - px) * (x - px) + long(y - py) * (y - py);
            // Raster order and a strict comparison break ties as the rule says.
            if (counts[static_cast<std::size_t>(y) * w + x] > 0 && (nx < 0 || d < best)) {
                best = d;
                nx = x;
                ny = y;
            }
        }
    return {nx, ny};
}

// Renders the scene once for all tests.
class Interpolation : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        out_ = std::make_unique<test::TempDir>();
        render::SessionOptions options;
        options.outdir = out_->path();
        Diagnostics diags;
        code_ = render::run_session(scene_path(), options, diags);
        // The coarse frame's sample count per pixel: which pixels were padded.
        coarse_counts_ = render::sample_counts_for_scene(scene_path(), {}, diags, kCoarseFrame);
        log_ = diags.format();
    }
    static void TearDownTestSuite() { out_.reset(); }
    void SetUp() override {
        ASSERT_EQ(code_, render::ExitCode::kOk) << log_;
        ASSERT_FALSE(coarse_counts_.empty()) << log_;
    }

    static std::unique_ptr<test::TempDir> out_;
    static render::ExitCode code_;
    static std::string log_;
    static std::vector<std::uint32_t> coarse_counts_;
};
std::unique_ptr<test::TempDir> Interpolation::out_;
render::ExitCode Interpolation::code_ = render::ExitCode::kFailed;
std::string Interpolation::log_;
std::vector<std::uint32_t> Interpolation::coarse_counts_;

TEST_F(Interpolation, TheDocStatesEveryFileTheSceneWritesAndTheRenderAgrees) {
    const auto rows = doc_values();
    ASSERT_GE(rows.size(), 40u) << "docs/interpolation.md's value tables were not found";
    Files files(out_->path());
    std::map<std::string, int> shown;
    for (const DocValue& r : rows) {
        ASSERT_NE(files.get(r.file), nullptr) << r.file << " is not written by the scene";
        const auto actual = files.pixel(r.file, r.x, r.y);
        // The doc prints 7 significant digits; labels must match exactly.
        expect_close(actual, r.values, 6e-7,
                     "doc row " + std::to_string(r.x) + " " + std::to_string(r.y) + " " + r.file);
        ++shown[r.file];
    }
    for (const auto& e : fs::directory_iterator(out_->path()))
        EXPECT_GT(shown[e.path().filename().string()], 0)
            << e.path().filename() << " is written but the doc shows no value of it";
}

TEST_F(Interpolation, EachFullFrameValueFollowsItsModesRule) {
    FullFrame frame;
    ASSERT_TRUE(frame.ok());
    Files files(out_->path());
    const bool print = std::getenv("FBTRACE_PRINT_SAMPLES") != nullptr;
    std::map<std::pair<int, int>, Expected> cache;
    int checked = 0;
    for (const DocValue& r : doc_values()) {
        if (r.file.rfind("coarse_", 0) == 0) continue;
        auto key = std::make_pair(r.x, r.y);
        if (!cache.count(key)) {
            const auto s = frame.samples(r.x, r.y);
            cache[key] = expected_values(s);
            if (print) {
                std::cout << "pixel " << r.x << " " << r.y << "\n";
                for (std::size_t i = 0; i < s.size(); ++i)
                    std::cout << "  " << i << " tag " << s[i].tag << " z " << s[i].z << " n "
                              << s[i].n.x << " " << s[i].n.y << " " << s[i].n.z << " m " << s[i].m.x
                              << " " << s[i].m.y << " " << s[i].m.z << " rgba " << s[i].rgba.r
                              << " " << s[i].rgba.g << " " << s[i].rgba.b << " " << s[i].rgba.a
                              << "\n";
            }
        }
        const Expected& e = cache[key];
        const auto it = e.by_file.find(stem(r.file));
        ASSERT_NE(it, e.by_file.end()) << r.file;
        const auto actual = files.pixel(r.file, r.x, r.y);
        // "Last", "lowest", "maximum" and the majority pick one sample: exact. Averages are
        // summed in another order than the resolver's: a float rounding apart.
        const bool pick = r.file.find("minus") != std::string::npos ||
                          r.file.find("tag") != std::string::npos || stem(r.file) == "coverage";
        expect_close(actual, it->second, pick ? 0.0 : 1e-6,
                     "rule at " + std::to_string(r.x) + " " + std::to_string(r.y) + " " + r.file);
        ++checked;
    }
    EXPECT_GE(checked, 30);
}

// Undersampled (samples -2 0): an unsampled pixel's `-` value is the nearest sampled pixel's
// (ties: lower row, then lower column); its `+` value is bridged bilinearly from the corners
// of its lattice cell, no-hit depths and null vectors left out, labels by maximum.
TEST_F(Interpolation, CoarseFramePadsUnsampledPixelsByEachModesRule) {
    const std::vector<std::uint32_t>& counts = coarse_counts_;
    Files files(out_->path());
    const fb::TypedImage* any = files.get("coarse_z_minus.zt");
    ASSERT_NE(any, nullptr);
    const int w = any->width, h = any->height;
    ASSERT_EQ(counts.size(), static_cast<std::size_t>(w) * h);
    auto sampled = [&](int x, int y) { return counts[static_cast<std::size_t>(y) * w + x] > 0; };
    constexpr int kSpacing = 4;  // level -2
    int padded = 0;
    for (const DocValue& r : doc_values()) {
        if (r.file.rfind("coarse_", 0) != 0) continue;
        const std::string what = std::to_string(r.x) + " " + std::to_string(r.y) + " " + r.file;
        ASSERT_FALSE(sampled(r.x, r.y)) << what << ": the doc's coarse pixels are unsampled ones";
        ++padded;
        const auto actual = files.pixel(r.file, r.x, r.y);
        if (r.file.find("minus") != std::string::npos) {
            const auto [nx, ny] = nearest_sampled(counts, w, h, r.x, r.y);
            EXPECT_EQ(actual, files.pixel(r.file, nx, ny)) << what << " vs " << nx << " " << ny;
            continue;
        }
        const int x0 = r.x / kSpacing * kSpacing, y0 = r.y / kSpacing * kSpacing;
        const int x1 = std::min(x0 + kSpacing, w - 1), y1 = std::min(y0 + kSpacing, h - 1);
        const double fx = double(r.x - x0) / (x1 - x0), fy = double(r.y - y0) / (y1 - y0);
        const struct {
            int x, y;
            double w;
        } corners[4] = {{x0, y0, (1 - fx) * (1 - fy)},
                        {x1, y0, fx * (1 - fy)},
                        {x0, y1, (1 - fx) * fy},
                        {x1, y1, fx * fy}};
        std::vector<double> sum(actual.size(), 0.0);
        double wsum = 0, label = 0;
        for (const auto& c : corners) {
            ASSERT_TRUE(sampled(c.x, c.y)) << what << ": corner " << c.x << " " << c.y;
            if (c.w == 0) continue;
            const auto v = files.pixel(r.file, c.x, c.y);
            if (r.file.find("tag") != std::string::npos) {
                label = std::max(label, v[0]);
                continue;
            }
            const bool excluded = std::all_of(v.begin(), v.end(), [](double d) { return d == 0; });
            if (excluded && r.file.find("rgba") == std::string::npos) continue;
            for (std::size_t k = 0; k < v.size(); ++k)
                sum[k] += c.w * v[k];
            wsum += c.w;
        }
        std::vector<double> expected(actual.size(), label);
        if (r.file.find("tag") == std::string::npos)
            for (std::size_t k = 0; k < sum.size(); ++k)
                expected[k] = wsum > 0 ? sum[k] / wsum : 0.0;
        if (r.file.find("_n_") != std::string::npos) {
            double len = 0;
            for (double v : sum)
                len += v * v;
            for (std::size_t k = 0; k < sum.size(); ++k)
                expected[k] = sum[k] / std::sqrt(len);
        }
        expect_close(actual, expected, 1e-6, "bridge at " + what);
    }
    EXPECT_GE(padded, 4);
}

// The pole (label 6, about 1.1 pixels wide) is in every row of the full frame it spans. The
// coarse lattice (every 4th column: 108, 112) never hits it: it survives only where another
// object's edge made the sampler refine to one sample per pixel. Padding does not restore it:
// `+` bridges from lattice corners that missed it, `-` copies it at most into the unsampled
// pixels whose nearest sampled pixel shows it.
TEST_F(Interpolation, ThePoleSurvivesTheCoarseFrameOnlyWhereItsPixelsWereSampled) {
    const std::vector<std::uint32_t>& counts = coarse_counts_;
    Files files(out_->path());
    const fb::TypedImage* full = files.get("tag_minus.tt");
    const fb::TypedImage* minus = files.get("coarse_tag_minus.tt");
    const fb::TypedImage* plus = files.get("coarse_tag_plus.tt");
    ASSERT_TRUE(full && minus && plus);
    const int w = full->width, h = full->height;
    constexpr std::uint32_t kPole = 6;
    constexpr int kColumn = 110, kTop = 108;  // the pole's pixel column and last row
    int kept = 0, lost = 0;
    for (int y = 0; y < h; ++y) {
        EXPECT_EQ(full->uint_at(kColumn, y, 0) == kPole, y <= kTop) << "row " << y;
        for (int x = 0; x < w; ++x) {
            if (x == kColumn) continue;
            EXPECT_NE(minus->uint_at(x, y, 0), kPole) << x << " " << y;
            EXPECT_NE(plus->uint_at(x, y, 0), kPole) << x << " " << y;
        }
        if (counts[static_cast<std::size_t>(y) * w + kColumn] > 0) {
            EXPECT_EQ(minus->uint_at(kColumn, y, 0), y <= kTop ? kPole : 0u) << "row " << y;
            EXPECT_EQ(plus->uint_at(kColumn, y, 0), y <= kTop ? kPole : 0u) << "row " << y;
            if (y <= kTop) ++kept;
            continue;
        }
        if (y <= kTop) ++lost;
        EXPECT_NE(plus->uint_at(kColumn, y, 0), kPole) << "row " << y;
        const auto [nx, ny] = nearest_sampled(counts, w, h, kColumn, y);
        EXPECT_EQ(minus->uint_at(kColumn, y, 0), minus->uint_at(nx, ny, 0)) << "row " << y;
    }
    EXPECT_GT(kept, 0);
    EXPECT_GT(lost, 3 * kept);  // most of it is gone
}

}  // namespace
}  // namespace fbtrace
