// Analytic render tests: scenes whose depths, normals, labels, motion vectors, placements
// and sample counts are known exactly.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <set>
#include <string>

#include "renderer/session.h"
#include "tests/support/render_support.h"

namespace fbtrace::render {
namespace {

using fb::BufferId;
using fb::Interp;

using test::at;
using test::camera;
using test::label_at;
using test::render_text;
using test::Rendered;
using test::square;

const char* kOptions = "options \"opt\"\n  samples 0 0\nend options\n";

TEST(Render, PlaneAtDepthTwoGivesExactDepthNormalAndLabel) {
    const std::string scene =
        std::string(kOptions) +
        camera(
            "  output \"-z\" \"null\" \"z\"\n  output \"+z\" \"null\" \"z\"\n"
            "  output \"-n\" \"null\" \"n\"\n  output \"tag\" \"null\" \"t\"\n") +
        square("plane", -2, 10, "tag 4294967295") +
        "instance \"plane_i\" \"plane\" end instance\n"
        "instgroup \"root\" \"cam_i\" \"plane_i\" end instgroup\n"
        "render \"root\" \"cam_i\" \"opt\"\n";
    Rendered r = render_text(scene);
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    const auto& set = r.buffers();
    for (int y = 0; y < 32; ++y) {
        for (int x = 0; x < 32; ++x) {
            EXPECT_NEAR(at(set, BufferId::kZ, Interp::kLast, x, y), 2.0f, 2e-6f);
            EXPECT_NEAR(at(set, BufferId::kZ, Interp::kInterpolate, x, y), 2.0f, 2e-6f);
            EXPECT_EQ(at(set, BufferId::kN, Interp::kLast, x, y, 0), 0.0f);
            EXPECT_EQ(at(set, BufferId::kN, Interp::kLast, x, y, 1), 0.0f);
            EXPECT_EQ(at(set, BufferId::kN, Interp::kLast, x, y, 2), 1.0f);
            EXPECT_EQ(label_at(set, BufferId::kTag, Interp::kLast, x, y), 4294967295u);
        }
    }
}

TEST(Render, LabelsAboveTwoToThe24Survive) {
    for (std::uint32_t label : {1u, 16777217u, 4000000001u, 4294967295u}) {
        const std::string scene = std::string(kOptions) +
                                  camera("  output \"tag\" \"null\" \"t\"\n", 4, 4) +
                                  square("plane", -2, 10) + "instance \"plane_i\" \"plane\" tag " +
                                  std::to_string(label) +
                                  " end instance\n"
                                  "instgroup \"root\" \"cam_i\" \"plane_i\" end instgroup\n"
                                  "render \"root\" \"cam_i\" \"opt\"\n";
        Rendered r = render_text(scene);
        ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
        EXPECT_EQ(label_at(r.buffers(), BufferId::kTag, Interp::kLast, 1, 2), label);
    }
}

TEST(Render, MotionTransformGivesItsMotionVector) {
    // world -> object: +0.5 in x at time 0, -0.5 at time 1: the object moves by (1, 0, 0).
    const std::string scene =
        "options \"opt\"\n  samples 0 0\n  motion on\nend options\n" +
        camera("  output \"-m\" \"null\" \"m\"\n  output \"+m\" \"null\" \"m\"\n") +
        square("card", 0, 1) +
        "instance \"card_i\" \"card\"\n"
        "  transform 1 0 0 0  0 1 0 0  0 0 1 0  0.5 0 5 1\n"
        "  motion transform 1 0 0 0  0 1 0 0  0 0 1 0  -0.5 0 5 1\n"
        "end instance\n"
        "instgroup \"root\" \"cam_i\" \"card_i\" end instgroup\n"
        "render \"root\" \"cam_i\" \"opt\"\n";
    Rendered r = render_text(scene);
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    const auto& set = r.buffers();
    // The card spans x in [-1.5, 0.5] at depth 5 at time 0: pixels left of centre.
    for (int y = 12; y < 20; ++y)
        for (int x = 6; x < 14; ++x)
            for (Interp m : {Interp::kLast, Interp::kInterpolate}) {
                EXPECT_NEAR(at(set, BufferId::kM, m, x, y, 0), 1.0f, 1e-5f);
                EXPECT_NEAR(at(set, BufferId::kM, m, x, y, 1), 0.0f, 1e-6f);
                EXPECT_NEAR(at(set, BufferId::kM, m, x, y, 2), 0.0f, 1e-6f);
            }
}

TEST(Render, VertexMotionVectorsGiveTheirMotion) {
    const std::string scene = "options \"opt\"\n  samples 0 0\n  motion on\nend options\n" +
                              camera("  output \"-m\" \"null\" \"m\"\n") +
                              "object \"card\"\n  group\n"
                              "    -1 -1 -4   1 -1 -4   1 1 -4   -1 1 -4   0.25 -0.5 0.125\n"
                              "    v 0 m 4  v 1 m 4  v 2 m 4  v 3 m 4\n"
                              "    c 0 1 2 3\n  end group\nend object\n"
                              "instance \"card_i\" \"card\" end instance\n"
                              "instgroup \"root\" \"cam_i\" \"card_i\" end instgroup\n"
                              "render \"root\" \"cam_i\" \"opt\"\n";
    Rendered r = render_text(scene);
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    const auto& set = r.buffers();
    for (int y = 10; y < 22; ++y)
        for (int x = 10; x < 22; ++x) {
            EXPECT_NEAR(at(set, BufferId::kM, Interp::kLast, x, y, 0), 0.25f, 1e-5f);
            EXPECT_NEAR(at(set, BufferId::kM, Interp::kLast, x, y, 1), -0.5f, 1e-5f);
            EXPECT_NEAR(at(set, BufferId::kM, Interp::kLast, x, y, 2), 0.125f, 1e-5f);
        }
}

TEST(Render, StaticSceneHasNullMotion) {
    const std::string scene = "options \"opt\"\n  samples 0 0\n  motion on\nend options\n" +
                              camera("  output \"-m\" \"null\" \"m\"\n") + square("plane", -2, 10) +
                              "instance \"plane_i\" \"plane\" end instance\n"
                              "instgroup \"root\" \"cam_i\" \"plane_i\" end instgroup\n"
                              "render \"root\" \"cam_i\" \"opt\"\n";
    Rendered r = render_text(scene);
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    for (int c = 0; c < 3; ++c)
        EXPECT_EQ(at(r.buffers(), BufferId::kM, Interp::kLast, 5, 5, c), 0.0f);
}

// Row-vector 4×4 product, written out here so the test does not share the renderer's maths.
struct M4 {
    double m[4][4];
};
M4 mul(const M4& a, const M4& b) {
    M4 r{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            for (int k = 0; k < 4; ++k)
                r.m[i][j] += a.m[i][k] * b.m[k][j];
    return r;
}
std::string mi(const M4& a) {
    std::string s;
    for (const auto& row : a.m)
        for (double v : row)
            s += std::to_string(v) + " ";
    return s;
}

TEST(Render, NestedInstgroupsPlaceObjectsByComposedTransforms) {
    // Outer instance: world -> group is a translation by (-1, 0.5, 6) (the group sits at
    // (1, -0.5, -6)). Inner instance: group -> object rotates 90° about Z. The square at object
    // z = 0 therefore faces the camera at world depth 6, centred at world (1, -0.5).
    const M4 outer = {{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {-1, 0.5, 6, 1}}};
    const M4 inner = {{{0, 1, 0, 0}, {-1, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};
    // Object from world = outer · inner (row vectors: p_obj = p_world · outer · inner).
    const M4 obj_from_world = mul(outer, inner);
    // The world point (1, -0.5, -6) must map to the object origin.
    const double p[4] = {1, -0.5, -6, 1};
    double q[4] = {0, 0, 0, 0};
    for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 4; ++k)
            q[j] += p[k] * obj_from_world.m[k][j];
    ASSERT_NEAR(q[0], 0, 1e-12);
    ASSERT_NEAR(q[1], 0, 1e-12);
    ASSERT_NEAR(q[2], 0, 1e-12);

    const std::string scene =
        std::string(kOptions) +
        camera("  output \"-z\" \"null\" \"z\"\n  output \"tag\" \"null\" \"t\"\n", 64, 64) +
        square("sq", 0, 0.25, "tag 9") + "instance \"inner\" \"sq\" transform " + mi(inner) +
        " end instance\n"
        "instgroup \"group\" \"inner\" end instgroup\n"
        "instance \"outer\" \"group\" transform " +
        mi(outer) +
        " end instance\n"
        "instgroup \"root\" \"cam_i\" \"outer\" end instgroup\n"
        "render \"root\" \"cam_i\" \"opt\"\n";
    Rendered r = render_text(scene);
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    const auto& set = r.buffers();
    // Project the centre: film x = X / depth (focal 1), raster = (film + 0.5) · 64.
    const int cx = static_cast<int>((1.0 / 6.0 + 0.5) * 64);
    const int cy = static_cast<int>((-0.5 / 6.0 + 0.5) * 64);
    EXPECT_EQ(label_at(set, BufferId::kTag, Interp::kLast, cx, cy), 9u);
    EXPECT_NEAR(at(set, BufferId::kZ, Interp::kLast, cx, cy), 6.0f, 1e-5f);
    // Half-size 0.25 at depth 6 is 0.0417 film units = 2.7 pixels: 4 pixels away is empty.
    EXPECT_EQ(label_at(set, BufferId::kTag, Interp::kLast, cx + 4, cy), 0u);
    EXPECT_EQ(label_at(set, BufferId::kTag, Interp::kLast, cx, cy - 4), 0u);
}

TEST(Render, NamespacedSceneRendersWhatItsNamesResolveTo) {
    // A global "sq" (tag 1, red) and "n::sq" (tag 2, green). Inside "n", "left" instances
    // "sq" (the inner one) with "m" (inner, green) and "right" the global "::sq" with "::m";
    // the camera, the instances and the instgroup are in "n", and the render statement
    // outside names them in full. A global "root" holds nothing, so rendering it would fail.
    const std::string red = "( \"ambient\" 1 0 0, \"ambience\" 1 1 1, \"diffuse\" 0 0 0 )";
    const std::string green = "( \"ambient\" 0 1 0, \"ambience\" 1 1 1, \"diffuse\" 0 0 0 )";
    const std::string scene =
        std::string(kOptions) + square("sq", -2, 0.3, "tag 1") +
        "material \"m\" \"mib_illum_lambert\" " + red +
        " end material\n"
        "instgroup \"root\" end instgroup\n"
        "namespace \"n\"\n" +
        camera("  output \"+rgba_fp\" \"null\" \"c\"\n  output \"tag\" \"null\" \"t\"\n") +
        square("sq", -2, 0.3, "tag 2") + "material \"m\" \"mib_illum_lambert\" " + green +
        " end material\n"
        "instance \"left\" \"sq\" material \"m\"\n"
        "  transform 1 0 0 0  0 1 0 0  0 0 1 0  0.5 0 0 1\nend instance\n"
        "instance \"right\" \"::sq\" material \"::m\"\n"
        "  transform 1 0 0 0  0 1 0 0  0 0 1 0  -0.5 0 0 1\nend instance\n"
        "instgroup \"root\" \"cam_i\" \"left\" \"right\" end instgroup\n"
        "end namespace\n"
        "render \"n::root\" \"n::cam_i\" \"opt\"\n";
    Rendered r = render_text(scene);
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    EXPECT_EQ(r.report.frames.at(0).camera_instance, "n::cam_i");
    const auto& set = r.buffers();
    // x = ∓0.5 at depth 2 is film ∓0.25, raster 8 and 24; half-size 0.3 is 4.8 pixels.
    EXPECT_EQ(label_at(set, BufferId::kTag, Interp::kLast, 8, 16), 2u);
    EXPECT_EQ(at(set, BufferId::kRgba, Interp::kInterpolate, 8, 16, 0), 0.0f);
    EXPECT_EQ(at(set, BufferId::kRgba, Interp::kInterpolate, 8, 16, 1), 1.0f);
    EXPECT_EQ(label_at(set, BufferId::kTag, Interp::kLast, 24, 16), 1u);
    EXPECT_EQ(at(set, BufferId::kRgba, Interp::kInterpolate, 24, 16, 0), 1.0f);
    EXPECT_EQ(at(set, BufferId::kRgba, Interp::kInterpolate, 24, 16, 1), 0.0f);
    for (int x : {2, 14, 16, 18, 30})
        EXPECT_EQ(label_at(set, BufferId::kTag, Interp::kLast, x, 16), 0u) << x;
}

// A half-plane edge (left half covered) for sampling tests.
std::string edge_scene(const std::string& samples, int w, int h) {
    return "options \"opt\"\n  samples " + samples + "\n  contrast 0.1 0.1 0.1 0.1\nend options\n" +
           camera("  output \"+rgba\" \"null\" \"c\"\n", w, h) +
           "object \"half\"\n  group\n    -10 -10 -2  0.013 -10 -2  0.013 10 -2  -10 10 -2\n"
           "    v 0 v 1 v 2 v 3\n    c 0 1 2 3\n  end group\nend object\n"
           "material \"white\" \"mib_illum_lambert\" ( \"ambient\" 1 1 1, \"ambience\" 1 1 1, "
           "\"diffuse\" 0 0 0 ) end material\n"
           "instance \"half_i\" \"half\" material \"white\" end instance\n"
           "instgroup \"root\" \"cam_i\" \"half_i\" end instgroup\n"
           "render \"root\" \"cam_i\" \"opt\"\n";
}

std::vector<std::uint32_t> counts_for(const std::string& scene_text) {
    test::TempDir dir;
    test::write_text(dir / "scene.mi", scene_text);
    Diagnostics diags;
    auto counts = sample_counts_for_scene(dir / "scene.mi", {}, diags);
    EXPECT_FALSE(diags.has_errors()) << diags.format();
    return counts;
}

TEST(Sampler, CountsPerPixelMatchTheLevel) {
    const int w = 37, h = 23;  // odd sizes: the last row and column are always sampled
    for (int level = -2; level <= 2; ++level) {
        const std::string l = std::to_string(level);
        const auto counts = counts_for(edge_scene(l + " " + l, w, h));
        ASSERT_EQ(counts.size(), static_cast<std::size_t>(w * h));
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const std::uint32_t c = counts[static_cast<std::size_t>(y * w + x)];
                if (level >= 0) {
                    EXPECT_EQ(c, 1u << (2 * level)) << x << "," << y;
                } else {
                    const int s = 1 << -level;
                    const bool on = (x % s == 0 || x == w - 1) && (y % s == 0 || y == h - 1);
                    EXPECT_EQ(c, on ? 1u : 0u) << "level " << level << " at " << x << "," << y;
                }
            }
    }
}

TEST(Sampler, RefinesOnlyWhereTheContrastIsExceeded) {
    const int w = 40, h = 8;
    const auto counts = counts_for(edge_scene("0 2", w, h));
    // The edge is at film x = 0.013 · 0.5: raster x = (0.0065 + 0.5) · 40 = 20.26.
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::uint32_t c = counts[static_cast<std::size_t>(y * w + x)];
            if (x <= 17 || x >= 23) {
                EXPECT_EQ(c, 1u) << x;  // flat: never refined
            }
            if (x == 20) {
                EXPECT_EQ(c, 16u) << x;  // the edge pixel reaches max
            }
        }
}

TEST(Sampler, UndersampledFramesFillEveryPixel) {
    Rendered r = render_text(edge_scene("-2 0", 37, 23));
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    const auto& set = r.buffers();
    // Far from the edge every pixel, sampled or not, is covered or empty as the plane is.
    EXPECT_FLOAT_EQ(at(set, BufferId::kRgba, Interp::kInterpolate, 3, 5, 3), 1.0f);
    EXPECT_FLOAT_EQ(at(set, BufferId::kRgba, Interp::kInterpolate, 33, 5, 3), 0.0f);
}

TEST(Render, ThreadCountDoesNotChangeTheBuffers) {
    const std::string scene = edge_scene("-1 2", 61, 47);
    SessionOptions one, two;
    one.threads = 1;
    two.threads = 2;
    Rendered a = render_text(scene, one);
    Rendered b = render_text(scene, two);
    ASSERT_EQ(a.code, ExitCode::kOk);
    ASSERT_EQ(b.code, ExitCode::kOk);
    const auto& pa = a.buffers().planes();
    const auto& pb = b.buffers().planes();
    ASSERT_EQ(pa.size(), pb.size());
    for (std::size_t i = 0; i < pa.size(); ++i) {
        EXPECT_EQ(pa[i].values, pb[i].values);
        EXPECT_EQ(pa[i].labels, pb[i].labels);
    }
}

}  // namespace
}  // namespace fbtrace::render

namespace fbtrace::render {
namespace {

using fb::BufferId;
using fb::Interp;
using test::at;
using test::camera;
using test::label_at;
using test::render_text;
using test::Rendered;
using test::square;

// A Lambert plane at z = -2 seen by the 32×32 camera at the origin, lit by `light` (placed at
// the origin by an identity instance); `extra` adds objects. One sample per pixel at the
// pixel centre.
std::string lit_plane(const std::string& light, const std::string& extra = "",
                      const std::string& extra_members = "") {
    return "options \"opt\"\n  samples 0 0\nend options\n" +
           camera("  output \"rgba_fp\" \"null\" \"c\"\n") + "light \"l\" " + light +
           " end light\n"
           "instance \"l_i\" \"l\" end instance\n"
           "material \"m\" \"mib_illum_lambert\" ( \"diffuse\" 0.5 0.5 0.5 ) end material\n" +
           square("plane", -2, 10) +
           "instance \"plane_i\" \"plane\" material \"m\" end instance\n" + extra +
           "instgroup \"root\" \"cam_i\" \"l_i\" \"plane_i\" " + extra_members +
           " end instgroup\nrender \"root\" \"cam_i\" \"opt\"\n";
}

// The film position of pixel p's centre (aperture 1, 32 pixels).
double film(int p) {
    return (p + 0.5) / 32.0 - 0.5;
}

TEST(Shading, PointLightFollowsLambertsCosine) {
    Rendered r = render_text(lit_plane("\"mib_light_point\" ( \"color\" 1 1 1 ) origin 0 0 0"));
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    for (int y : {0, 9, 16, 31})
        for (int x : {0, 5, 16, 30}) {
            // Hit point (2fx, 2fy, -2); the light at the origin: cos = 2 / |P|.
            const double fx = film(x), fy = film(y);
            const double expected = 0.5 * 2.0 / std::sqrt(4 * fx * fx + 4 * fy * fy + 4);
            EXPECT_NEAR(at(r.buffers(), BufferId::kRgba, Interp::kInterpolate, x, y, 0), expected,
                        1e-5)
                << x << "," << y;
            EXPECT_FLOAT_EQ(at(r.buffers(), BufferId::kRgba, Interp::kInterpolate, x, y, 3), 1.0f);
        }
}

TEST(Shading, InfiniteLightIsUniform) {
    Rendered r =
        render_text(lit_plane("\"mib_light_infinite\" ( \"color\" 1 1 1 ) direction 0 0 -1"));
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    for (int x : {0, 16, 31})
        EXPECT_NEAR(at(r.buffers(), BufferId::kRgba, Interp::kInterpolate, x, 7, 1), 0.5, 1e-6);
}

TEST(Shading, SpotLightIsDarkOutsideItsSpread) {
    // spread cos 0.99 (8.1°): on the plane at depth 2 the lit disc has radius 2·tan(8.1°) =
    // 0.285, i.e. film radius 0.143: pixels near the centre are lit, the corners are dark.
    Rendered r = render_text(lit_plane(
        "\"mib_light_spot\" ( \"color\" 1 1 1, \"cone\" 0.995 ) origin 0 0 0 direction 0 0 -1 "
        "spread 0.99"));
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    EXPECT_GT(at(r.buffers(), BufferId::kRgba, Interp::kInterpolate, 16, 16, 0), 0.45f);
    EXPECT_EQ(at(r.buffers(), BufferId::kRgba, Interp::kInterpolate, 0, 0, 0), 0.0f);
    EXPECT_EQ(at(r.buffers(), BufferId::kRgba, Interp::kInterpolate, 31, 16, 0), 0.0f);
}

TEST(Shading, OccluderCastsAShadowEvenWhenInvisible) {
    const std::string occluder = square("blocker", -1, 0.1, "visible off") +
                                 "instance \"blocker_i\" \"blocker\" end instance\n";
    Rendered r =
        render_text(lit_plane("\"mib_light_point\" ( \"color\" 1 1 1, \"shadow\" on ) origin 0 0 0",
                              occluder, "\"blocker_i\""),
                    {});
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    // The blocker (half-size 0.1 at depth 1) shadows film |x| < 0.1: pixels 13..18.
    EXPECT_EQ(at(r.buffers(), BufferId::kRgba, Interp::kInterpolate, 16, 16, 0), 0.0f);
    EXPECT_EQ(at(r.buffers(), BufferId::kRgba, Interp::kInterpolate, 16, 16, 3), 1.0f);  // seen
    EXPECT_GT(at(r.buffers(), BufferId::kRgba, Interp::kInterpolate, 5, 16, 0), 0.4f);   // lit
}

TEST(Camera, OrthographicDepthIsTheDistanceToThePlane) {
    // focal infinity: parallel rays; aperture 2 is the film width in scene units.
    const std::string scene = std::string(kOptions) +
                              "camera \"cam\"\n  output \"-z\" \"null\" \"z\"\n  output \"tag\" "
                              "\"null\" \"t\"\n  focal infinity\n  aperture 2\n  aspect 1\n"
                              "  resolution 20 20\nend camera\n"
                              "instance \"cam_i\" \"cam\" end instance\n" +
                              square("sq", -3, 0.5, "tag 4") +
                              "instance \"sq_i\" \"sq\" end instance\n"
                              "instgroup \"root\" \"cam_i\" \"sq_i\" end instgroup\n"
                              "render \"root\" \"cam_i\" \"opt\"\n";
    Rendered r = render_text(scene);
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    // The square spans x, y in [-0.5, 0.5): raster 5..14 of 20 at every depth.
    for (int x = 0; x < 20; ++x) {
        const bool inside = x >= 5 && x < 15;
        EXPECT_EQ(label_at(r.buffers(), BufferId::kTag, Interp::kLast, x, 10), inside ? 4u : 0u)
            << x;
        EXPECT_NEAR(at(r.buffers(), BufferId::kZ, Interp::kLast, x, 10), inside ? 3.0f : 0.0f,
                    1e-6f);
    }
}

TEST(Sampler, SamplelockKeepsPositionsFromFrameToFrame) {
    auto frames = [&](const std::string& lock) {
        std::string scene =
            "options \"opt\"\n  samples 0 0\n  jitter 1\n  samplelock " + lock + "\nend options\n";
        for (int f : {1, 2})
            scene += "camera \"cam" + std::to_string(f) +
                     "\"\n  output \"+rgba\" \"null\" \"c\"\n"
                     "  focal 1\n  aperture 1\n  resolution 16 16\n  frame " +
                     std::to_string(f) + "\nend camera\ninstance \"ci" + std::to_string(f) +
                     "\" \"cam" + std::to_string(f) + "\" end instance\n";
        scene +=
            "object \"tri\"\n  group\n    -1 -1 -2  1 -0.7 -2  0.2 1 -2\n    v 0 v 1 v 2\n"
            "    c 0 1 2\n  end group\nend object\n"
            "instance \"tri_i\" \"tri\" end instance\n"
            "instgroup \"root\" \"ci1\" \"ci2\" \"tri_i\" end instgroup\n"
            "render \"root\" \"ci1\" \"opt\"\nrender \"root\" \"ci2\" \"opt\"\n";
        Rendered r = render_text(scene);
        EXPECT_EQ(r.code, ExitCode::kOk) << r.diags.format();
        EXPECT_EQ(r.report.frames.size(), 2u);
        return r.buffers(0).planes()[0].values == r.buffers(1).planes()[0].values;
    };
    EXPECT_TRUE(frames("on"));
    EXPECT_FALSE(frames("off"));
}

}  // namespace
}  // namespace fbtrace::render

namespace fbtrace::render {
namespace {

// Two quads meeting at film x = 0.0625, the centre of pixel column 4 of an 8-pixel image:
// label 7 at depth `zl` on the left, label `right_label` at depth `zr` on the right.
std::string split_scene(double zl, double zr, int right_label, bool with_right = true) {
    auto quad = [](const std::string& name, double x0, double x1, double z, int tag) {
        auto f = [](double v) { return std::to_string(v); };
        return "object \"" + name + "\" tag " + std::to_string(tag) + "\n  group\n    " + f(x0) +
               " -10 " + f(-z) + "  " + f(x1) + " -10 " + f(-z) + "  " + f(x1) + " 10 " + f(-z) +
               "  " + f(x0) + " 10 " + f(-z) +
               "\n    v 0 v 1 v 2 v 3\n    c 0 1 2 3\n  end group\nend object\n"
               "instance \"" +
               name + "_i\" \"" + name + "\" end instance\n";
    };
    return "options \"opt\"\n  samples 2 2\n  jitter 0\nend options\n" +
           camera(
               "  output \"coverage\" \"null\" \"c\"\n  output \"-tag\" \"null\" \"t\"\n"
               "  output \"+z\" \"null\" \"z\"\n  output \"-z\" \"null\" \"z\"\n",
               8, 8) +
           quad("left", -20, 0.0625 * zl, zl, 7) +
           (with_right ? quad("right", 0.0625 * zr, 20, zr, right_label) : "") +
           "instgroup \"root\" \"cam_i\" \"left_i\"" + (with_right ? " \"right_i\"" : "") +
           " end instgroup\nrender \"root\" \"cam_i\" \"opt\"\n";
}

TEST(Coverage, EdgeThroughPixelCentresGivesExactlyOneHalfAndTheTieRule) {
    {  // equal counts: the nearer object wins
        Rendered r = render_text(split_scene(2, 3, 3));
        ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
        for (int y = 0; y < 8; ++y) {
            EXPECT_EQ(at(r.buffers(), BufferId::kCoverage, Interp::kLast, 4, y), 0.5f);
            EXPECT_EQ(label_at(r.buffers(), BufferId::kTag, Interp::kLast, 4, y), 7u);
            // coupled: -z is the depth of the majority object
            EXPECT_NEAR(at(r.buffers(), BufferId::kZ, Interp::kLast, 4, y), 2.0f, 1e-5f);
            EXPECT_EQ(at(r.buffers(), BufferId::kCoverage, Interp::kLast, 2, y), 1.0f);
        }
    }
    {  // equal counts and depths: the smaller label wins
        Rendered r = render_text(split_scene(2, 2, 3));
        ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
        EXPECT_EQ(at(r.buffers(), BufferId::kCoverage, Interp::kLast, 4, 3), 0.5f);
        EXPECT_EQ(label_at(r.buffers(), BufferId::kTag, Interp::kLast, 4, 3), 3u);
    }
}

TEST(Coverage, PlaneHalfOverBackgroundKeepsItsDepthInPlusZ) {
    Rendered r = render_text(split_scene(2, 3, 3, /*with_right=*/false));
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    for (int y = 0; y < 8; ++y) {
        EXPECT_EQ(at(r.buffers(), BufferId::kCoverage, Interp::kLast, 4, y), 0.5f);
        EXPECT_NEAR(at(r.buffers(), BufferId::kZ, Interp::kInterpolate, 4, y), 2.0f, 2e-6f);
        EXPECT_EQ(at(r.buffers(), BufferId::kZ, Interp::kInterpolate, 6, y), 0.0f);
    }
}

// At samples -2 0 every pixel gets a value, and the `-` buffers hold only values that were
// really sampled: with jitter 0 the coarse samples are the pixel-centre samples of a full
// samples 0 0 render, so every `-` value must occur in that render.
TEST(Coverage, UndersampledMinusBuffersHoldSampledValues) {
    auto scene = [](const std::string& samples) {
        return "options \"opt\"\n  samples " + samples + "\n  jitter 0\nend options\n" +
               camera(
                   "  output \"-z\" \"null\" \"z\"\n  output \"-tag\" \"null\" \"t\"\n"
                   "  output \"-n\" \"null\" \"n\"\n  output \"+z\" \"null\" \"z\"\n",
                   45, 29) +
               "object \"ground\" tag 1\n  group\n    -50 -1 5  50 -1 5  50 -1 -60  -50 -1 -60\n"
               "    v 0 v 1 v 2 v 3\n    c 0 1 2 3\n  end group\nend object\n"
               "instance \"ground_i\" \"ground\" end instance\n"
               "object \"wall\" tag 2\n  group\n    -50 -50 -30  50 -50 -30  50 50 -30  -50 50 "
               "-30\n"
               "    v 0 v 1 v 2 v 3\n    c 0 1 2 3\n  end group\nend object\n"
               "instance \"wall_i\" \"wall\" end instance\n" +
               square("card", -3, 0.4, "tag 3") +
               "instance \"card_i\" \"card\" transform 0.8 0.6 0 0  -0.6 0.8 0 0  0 0 1 0  0.2 0 0 "
               "1 "
               "end instance\n"
               "instgroup \"root\" \"cam_i\" \"ground_i\" \"wall_i\" \"card_i\" end instgroup\n"
               "render \"root\" \"cam_i\" \"opt\"\n";
    };
    Rendered coarse = render_text(scene("-2 0"));
    Rendered full = render_text(scene("0 0"));
    ASSERT_EQ(coarse.code, ExitCode::kOk) << coarse.diags.format();
    ASSERT_EQ(full.code, ExitCode::kOk) << full.diags.format();
    const auto& c = coarse.buffers();
    const auto& f = full.buffers();
    std::set<float> depths;
    std::set<std::uint32_t> labels;
    std::set<std::array<float, 3>> normals;
    for (int y = 0; y < 29; ++y)
        for (int x = 0; x < 45; ++x) {
            depths.insert(at(f, BufferId::kZ, Interp::kLast, x, y));
            labels.insert(label_at(f, BufferId::kTag, Interp::kLast, x, y));
            normals.insert({at(f, BufferId::kN, Interp::kLast, x, y, 0),
                            at(f, BufferId::kN, Interp::kLast, x, y, 1),
                            at(f, BufferId::kN, Interp::kLast, x, y, 2)});
        }
    for (int y = 0; y < 29; ++y)
        for (int x = 0; x < 45; ++x) {
            const float z = at(c, BufferId::kZ, Interp::kLast, x, y);
            EXPECT_GT(z, 0.0f) << x << "," << y;  // everything is covered: every pixel filled
            EXPECT_TRUE(depths.count(z)) << x << "," << y;
            EXPECT_GT(at(c, BufferId::kZ, Interp::kInterpolate, x, y), 0.0f);
            EXPECT_TRUE(labels.count(label_at(c, BufferId::kTag, Interp::kLast, x, y)));
            EXPECT_TRUE(normals.count({at(c, BufferId::kN, Interp::kLast, x, y, 0),
                                       at(c, BufferId::kN, Interp::kLast, x, y, 1),
                                       at(c, BufferId::kN, Interp::kLast, x, y, 2)}));
        }
}

}  // namespace
}  // namespace fbtrace::render

namespace fbtrace::render {
namespace {

TEST(UserBuffers, EveryContentHoldsWhatItNames) {
    const std::string scene =
        "options \"opt\"\n  samples 1 1\n  jitter 0\n"
        "  frame buffer 0 \"+rgba_fp\"\n  \"fb0 content\" \"material\"\n"
        "  frame buffer 1 \"-rgb_fp\"\n  \"fb1 content\" \"P\"\n"
        "  frame buffer 2 \"-n\"\n  \"fb2 content\" \"Ng\"\n"
        "  frame buffer 3 \"-tag\"\n  \"fb3 content\" \"instance\"\n"
        "  frame buffer 4 \"-tag\"\n  \"fb4 content\" \"primitive\"\n"
        "  frame buffer 5 \"+a_fp\"\n  \"fb5 content\" \"samples\"\n"
        "  frame buffer 6 \"+rgba_fp\"\n  \"fb6 content\" \"albedo\"\n"
        "  frame buffer 7 \"-vta\"\n  \"fb7 content\" \"uv\"\n"
        "end options\n" +
        camera(
            "  output \"fb0\" \"null\" \"a\"\n  output \"fb1\" \"null\" \"b\"\n"
            "  output \"fb2\" \"null\" \"c\"\n  output \"fb3\" \"null\" \"d\"\n"
            "  output \"fb4\" \"null\" \"e\"\n  output \"fb5\" \"null\" \"f\"\n"
            "  output \"fb6\" \"null\" \"g\"\n  output \"fb7\" \"null\" \"h\"\n",
            8, 8) +
        "material \"m\" \"mib_illum_lambert\" ( \"diffuse\" 0.1 0.2 0.3, \"fb0\" 0.25 0.5 0.75 1 "
        ") end material\n"
        "object \"plane\"\n  group\n    -9 -9 -2  9 -9 -2  9 9 -2  -9 9 -2  0.25 0.75 0\n"
        "    v 0 t 4  v 1 t 4  v 2 t 4  v 3 t 4\n    c 0 1 2 3\n  end group\nend object\n"
        "instance \"plane_i\" \"plane\" material \"m\" end instance\n"
        "instgroup \"root\" \"cam_i\" \"plane_i\" end instgroup\n"
        "render \"root\" \"cam_i\" \"opt\"\n";
    Rendered r = render_text(scene);
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    const auto& b = r.buffers();
    auto user = [&](int n, fb::Interp m) { return b.find(fb::user_buffer(n), m); };
    const int x = 2, y = 5;
    const std::size_t i = static_cast<std::size_t>(y * 8 + x);
    const fb::Plane* material = user(0, Interp::kInterpolate);
    EXPECT_FLOAT_EQ(material->values[4 * i + 1], 0.5f);
    EXPECT_FLOAT_EQ(material->values[4 * i + 2], 0.75f);
    // P: the last of the 2x2 samples sits at raster (x + 0.75, y + 0.75), depth 2.
    const fb::Plane* p = user(1, Interp::kLast);
    EXPECT_NEAR(p->values[3 * i + 0], 2 * ((x + 0.75) / 8 - 0.5), 1e-5);
    EXPECT_NEAR(p->values[3 * i + 1], 2 * ((y + 0.75) / 8 - 0.5), 1e-5);
    EXPECT_NEAR(p->values[3 * i + 2], -2.0, 1e-5);
    const fb::Plane* ng = user(2, Interp::kLast);
    EXPECT_EQ(ng->values[3 * i + 2], 1.0f);
    EXPECT_EQ(user(3, Interp::kLast)->labels[i], 1u);  // the first placed object
    const std::uint32_t prim = user(4, Interp::kLast)->labels[i];
    EXPECT_TRUE(prim == 1u || prim == 2u) << prim;               // the quad's two triangles, + 1
    EXPECT_FLOAT_EQ(user(5, Interp::kInterpolate)->values[i], 4.0f);  // samples 1 1: 4 per pixel
    const fb::Plane* albedo = user(6, Interp::kInterpolate);
    EXPECT_FLOAT_EQ(albedo->values[4 * i + 0], 0.1f);
    EXPECT_FLOAT_EQ(albedo->values[4 * i + 2], 0.3f);
    const fb::Plane* uv = user(7, Interp::kLast);
    EXPECT_FLOAT_EQ(uv->values[2 * i + 0], 0.25f);
    EXPECT_FLOAT_EQ(uv->values[2 * i + 1], 0.75f);
}

TEST(UserBuffers, LightingContentsAndTime) {
    const std::string scene =
        "options \"opt\"\n  samples 0 0\n  motion on\n  shutter 0.25 0.75\n"
        "  frame buffer 0 \"-rgb_fp\"\n  \"fb0 content\" \"diffuse\"\n"
        "  frame buffer 1 \"-rgb_fp\"\n  \"fb1 content\" \"specular\"\n"
        "  frame buffer 2 \"-a_fp\"\n  \"fb2 content\" \"shadow\"\n"
        "  frame buffer 3 \"-a_fp\"\n  \"fb3 content\" \"time\"\n"
        "end options\n" +
        camera(
            "  output \"fb0\" \"null\" \"a\"\n  output \"fb1\" \"null\" \"b\"\n"
            "  output \"fb2\" \"null\" \"c\"\n  output \"fb3\" \"null\" \"d\"\n",
            16, 16) +
        "light \"l\" \"mib_light_infinite\" ( \"color\" 1 1 1, \"shadow\" on ) direction 0 0 -1 "
        "end light\n"
        "instance \"l_i\" \"l\" end instance\n"
        "material \"m\" \"mib_illum_phong\" ( \"diffuse\" 0.5 0.5 0.5, \"specular\" 0.2 0.2 0.2, "
        "\"exponent\" 10 ) end material\n" +
        square("plane", -2, 10) + "instance \"plane_i\" \"plane\" material \"m\" end instance\n" +
        square("blocker", -1, 0.2, "visible off") +
        "instance \"blocker_i\" \"blocker\" end instance\n"
        "instgroup \"root\" \"cam_i\" \"l_i\" \"plane_i\" \"blocker_i\" end instgroup\n"
        "render \"root\" \"cam_i\" \"opt\"\n";
    Rendered r = render_text(scene);
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    const auto& b = r.buffers();
    auto at_user = [&](int n, int x, int y, int c) {
        const fb::Plane* p = b.find(fb::user_buffer(n), Interp::kLast);
        return p->values[p->index(16, x, y) + static_cast<std::size_t>(c)];
    };
    // Lit pixel (1, 1): the light comes straight down the view axis (cos = 1).
    EXPECT_NEAR(at_user(0, 1, 1, 0), 0.5f, 1e-6f);
    EXPECT_GT(at_user(1, 1, 1, 0), 0.0f);
    EXPECT_FLOAT_EQ(at_user(2, 1, 1, 0), 1.0f);
    // Centre pixel: in the blocker's shadow.
    EXPECT_EQ(at_user(0, 8, 8, 0), 0.0f);
    EXPECT_EQ(at_user(2, 8, 8, 0), 0.0f);
    // Sample times lie in the shutter interval.
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            EXPECT_GE(at_user(3, x, y, 0), 0.25f);
            EXPECT_LT(at_user(3, x, y, 0), 0.75f);
        }
}

}  // namespace
}  // namespace fbtrace::render
