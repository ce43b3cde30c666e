// Hard cases: numerical stability and limits, each with its tolerance stated (issue 7).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "framebuffers/convert.h"
#include "output/formats/format.h"
#include "tests/support/render_support.h"

namespace fbtrace {
namespace {

using fb::BufferId;
using fb::Interp;
using test::at;
using test::label_at;

std::string num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

// A closed latitude/longitude sphere of radius r around `c` as OBJ text: shared vertices, one
// vertex at each pole, so many triangles meet at single points.
std::string sphere_obj(int rings, int segments, double r) {
    std::string s;
    const double pi = 3.14159265358979323846;
    s += "v 0 " + num(r) + " 0\n";
    for (int i = 1; i < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            const double t = pi * i / rings, p = 2 * pi * j / segments;
            s += "v " + num(r * std::sin(t) * std::cos(p)) + " " + num(r * std::cos(t)) + " " +
                 num(r * std::sin(t) * std::sin(p)) + "\n";
        }
    s += "v 0 " + num(-r) + " 0\n";
    const int bottom = 2 + (rings - 1) * segments;
    auto ring = [&](int i, int j) { return 2 + (i - 1) * segments + (j % segments); };
    for (int j = 0; j < segments; ++j)
        s += "f 1 " + std::to_string(ring(1, j + 1)) + " " + std::to_string(ring(1, j)) + "\n";
    for (int i = 1; i + 1 < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            s += "f " + std::to_string(ring(i, j)) + " " + std::to_string(ring(i, j + 1)) + " " +
                 std::to_string(ring(i + 1, j + 1)) + "\n";
            s += "f " + std::to_string(ring(i, j)) + " " + std::to_string(ring(i + 1, j + 1)) +
                 " " + std::to_string(ring(i + 1, j)) + "\n";
        }
    for (int j = 0; j < segments; ++j)
        s += "f " + std::to_string(bottom) + " " + std::to_string(ring(rings - 1, j)) + " " +
             std::to_string(ring(rings - 1, j + 1)) + "\n";
    return s;
}

// Watertight: from inside a closed mesh, no camera ray may leak through a shared edge or
// vertex. Tolerance: zero misses in 64×64 pixels × 16 samples, looking at the pole (24
// triangles meet there) and along the seam.
TEST(Hard, ClosedMeshIsWatertightFromInside) {
    for (const char* orientation : {"1 0 0 0  0 0 -1 0  0 1 0 0  0 0 0 1",     // up, at the pole
                                    "0 0 1 0  0 1 0 0  -1 0 0 0  0 0 0 1"}) {  // along the seam
        test::TempDir dir;
        test::write_text(dir / "sphere.obj", sphere_obj(12, 24, 3.0));
        const std::string scene =
            "options \"opt\"\n  samples 2 2\n  jitter 1\nend options\n"
            "camera \"cam\"\n  output \"coverage\" \"null\" \"c\"\n  output \"-z\" \"null\" \"z\"\n"
            "  focal 0.5\n  aperture 1\n  aspect 1\n  resolution 64 64\nend camera\n"
            "instance \"cam_i\" \"cam\" transform " +
            std::string(orientation) +
            " end instance\n"
            "object \"ball\" tag 1 file \"sphere.obj\" end object\n"
            "instance \"ball_i\" \"ball\" end instance\n"
            "instgroup \"root\" \"cam_i\" \"ball_i\" end instgroup\nrender \"root\" \"cam_i\" "
            "\"opt\"\n";
        const test::Rendered r = test::render_text_in(dir, scene);
        ASSERT_EQ(r.code, render::ExitCode::kOk) << r.diags.format();
        int leaks = 0;
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x)
                if (at(r.buffers(), BufferId::kCoverage, Interp::kLast, x, y) != 1.0f) ++leaks;
        EXPECT_EQ(leaks, 0) << orientation;
    }
}

// A lit plane with nothing above it must be lit everywhere (no self-shadowing "acne") and its
// depth must be smooth, both 1e6 units from the origin and at a 1e-4 scale. Tolerances: every
// pixel lit; depth within 1e-6 relative at the small scale and within 8 float steps of 1e6
// (0.5 units) far from the origin, where single-precision rays carry that error.
TEST(Hard, FarFromTheOriginAndTinyScenesHaveNoShadowAcne) {
    struct Case {
        double offset, scale, depth_tolerance;
    };
    for (const Case c : {Case{1e6, 1.0, 0.5}, Case{0.0, 1e-4, 1e-6 * 2e-4}, Case{0.0, 1.0, 2e-6}}) {
        auto p = [&](double v, double o) { return num(v * c.scale + o); };
        const double o = c.offset;
        // The camera looks down -Z from (o, o, o); the plane z = o - 2·scale faces it; the light
        // sits between them.
        const std::string scene =
            "options \"opt\"\n  samples 1 1\n  jitter 1\nend options\n"
            "camera \"cam\"\n  output \"+rgba\" \"null\" \"c\"\n  output \"-z\" \"null\" \"z\"\n"
            "  focal 1\n  aperture 1\n  aspect 1\n  resolution 32 32\n  clip " +
            num(1e-3 * c.scale) +
            " 1e9\nend camera\n"
            "instance \"cam_i\" \"cam\" transform 1 0 0 0  0 1 0 0  0 0 1 0  " +
            num(-o) + " " + num(-o) + " " + num(-o) +
            " 1 end instance\n"
            "light \"l\" \"mib_light_point\" ( \"color\" 1 1 1, \"shadow\" on ) origin " +
            p(0.3, o) + " " + p(0.2, o) + " " + p(-1, o) +
            " end light\ninstance \"l_i\" \"l\" end instance\n"
            "material \"m\" \"mib_illum_lambert\" ( \"diffuse\" 1 1 1 ) end material\n"
            "object \"plane\" tag 1 group " +
            p(-5, o) + " " + p(-5, o) + " " + p(-2, o) + "  " + p(5, o) + " " + p(-5, o) + " " +
            p(-2, o) + "  " + p(5, o) + " " + p(5, o) + " " + p(-2, o) + "  " + p(-5, o) + " " +
            p(5, o) + " " + p(-2, o) +
            " v 0 v 1 v 2 v 3 c 0 1 2 3 end group end object\n"
            "instance \"plane_i\" \"plane\" material \"m\" end instance\n"
            "instgroup \"root\" \"cam_i\" \"l_i\" \"plane_i\" end instgroup\n"
            "render \"root\" \"cam_i\" \"opt\"\n";
        const test::Rendered r = test::render_text(scene);
        ASSERT_EQ(r.code, render::ExitCode::kOk) << r.diags.format();
        int dark = 0;
        double worst = 0;
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) {
                if (!(at(r.buffers(), BufferId::kRgba, Interp::kInterpolate, x, y, 0) > 0.0f))
                    ++dark;
                worst = std::max(
                    worst,
                    std::fabs(at(r.buffers(), BufferId::kZ, Interp::kLast, x, y) - 2.0 * c.scale));
            }
        EXPECT_EQ(dark, 0) << "offset " << c.offset << " scale " << c.scale;
        EXPECT_LE(worst, c.depth_tolerance) << "offset " << c.offset << " scale " << c.scale;
    }
}

// Grazing rays: a ground plane 0.5 below the camera, 5000 units long, seen towards the horizon
// where rays meet it at a few hundredths of a degree: finite depths, unit normals facing the ray.
TEST(Hard, GrazingRaysGiveFiniteDepthsAndFacingNormals) {
    const std::string scene =
        "options \"opt\"\n  samples 1 1\n  jitter 1\nend options\n" +
        test::camera(
            "  output \"-n\" \"null\" \"n\"\n  output \"+z\" \"null\" \"z\"\n  output \"+rgba\" "
            "\"null\" \"c\"\n") +
        "light \"l\" \"mib_light_infinite\" ( \"color\" 1 1 1, \"shadow\" on ) direction 0 -1 -1 "
        "end light\n"
        "instance \"l_i\" \"l\" end instance\n"
        "object \"p\" tag 1 group -5000 0 5  5000 0 5  5000 0 -5000  -5000 0 -5000 v 0 v 1 v 2 v 3 "
        "c 0 1 2 3 end group end object\n"
        "instance \"p_i\" \"p\" transform 1 0 0 0  0 1 0 0  0 0 1 0  0 0.5 0 1 end instance\n"
        "instgroup \"root\" \"cam_i\" \"l_i\" \"p_i\" end instgroup\nrender \"root\" \"cam_i\" "
        "\"opt\"\n";
    const test::Rendered r = test::render_text(scene);
    ASSERT_EQ(r.code, render::ExitCode::kOk) << r.diags.format();
    int hits = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            const float z = at(r.buffers(), BufferId::kZ, Interp::kInterpolate, x, y);
            ASSERT_TRUE(std::isfinite(z));
            EXPECT_TRUE(
                std::isfinite(at(r.buffers(), BufferId::kRgba, Interp::kInterpolate, x, y, 0)));
            if (z <= 0) continue;
            ++hits;
            const float n[3] = {at(r.buffers(), BufferId::kN, Interp::kLast, x, y, 0),
                                at(r.buffers(), BufferId::kN, Interp::kLast, x, y, 1),
                                at(r.buffers(), BufferId::kN, Interp::kLast, x, y, 2)};
            EXPECT_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0, 1e-5);
            // The ray through the pixel goes roughly along -Z; the normal must face it.
            const double fx = (x + 0.5) / 32 - 0.5, fy = (y + 0.5) / 32 - 0.5;
            EXPECT_LE(n[0] * fx + n[1] * fy - n[2], 1e-6);
        }
    EXPECT_GT(hits, 0);
}

// Degenerate triangles (zero area, repeated and collinear vertices) never produce hits,
// NaN normals or errors; the good triangle beside them renders.
TEST(Hard, DegenerateTrianglesAreHarmless) {
    test::TempDir dir;
    test::write_text(dir / "d.obj",
                     "v -1 -1 -3\nv 1 -1 -3\nv 0 1 -3\nv 2 2 -3\nv 3 3 -3\nv 4 4 -3\n"
                     "f 1 2 3\nf 1 1 2\nf 4 5 6\nf 2 2 2\nf 4 5 6 5\n");
    const std::string scene =
        "options \"opt\"\n  samples 1 1\nend options\n" +
        test::camera("  output \"-n\" \"null\" \"n\"\n  output \"tag\" \"null\" \"t\"\n") +
        "object \"d\" tag 9 file \"d.obj\" end object\n"
        "instance \"d_i\" \"d\" end instance\n"
        "object \"g\" tag 3 group 0 0 -2  1 1 -2  2 2 -2  3 3 -2 v 0 v 1 v 2 v 3 "
        "p 0 1 2 3 end group end object\n"
        "instance \"g_i\" \"g\" end instance\n"
        "instgroup \"root\" \"cam_i\" \"d_i\" \"g_i\" end instgroup\n"
        "render \"root\" \"cam_i\" \"opt\"\n";
    const test::Rendered r = test::render_text_in(dir, scene);
    ASSERT_EQ(r.code, render::ExitCode::kOk) << r.diags.format();
    int nines = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            for (int c = 0; c < 3; ++c)
                EXPECT_TRUE(std::isfinite(at(r.buffers(), BufferId::kN, Interp::kLast, x, y, c)));
            const std::uint32_t t = label_at(r.buffers(), BufferId::kTag, Interp::kLast, x, y);
            EXPECT_NE(t, 3u);  // the collinear polygon has no area
            nines += t == 9;
        }
    EXPECT_GT(nines, 50);  // the good triangle covers about a sixth of the frame
}

// Coplanar overlapping faces: whichever label a ray reports, it is the same for any thread
// count and any tiling, run after run.
TEST(Hard, CoplanarOverlapsGiveDeterministicLabels) {
    const std::string scene =
        "options \"opt\"\n  samples 1 2\n  jitter 1\nend options\n" +
        test::camera("  output \"tag\" \"null\" \"t\"\n  output \"coverage\" \"null\" \"c\"\n", 48,
                     48) +
        test::square("a", -3, 1, "tag 1") + test::square("b", -3, 1, "tag 2") +
        "instance \"a_i\" \"a\" end instance\n"
        "instance \"b_i\" \"b\" transform 0.8 0.6 0 0  -0.6 0.8 0 0  0 0 1 0  0 0 0 1 end "
        "instance\n"
        "instgroup \"root\" \"cam_i\" \"a_i\" \"b_i\" end instgroup\nrender \"root\" \"cam_i\" "
        "\"opt\"\n";
    render::SessionOptions one, two;
    one.threads = 1;
    two.threads = 2;
    const test::Rendered a = test::render_text(scene, one);
    const test::Rendered b = test::render_text(scene, two);
    const test::Rendered c = test::render_text(scene, two);
    ASSERT_EQ(a.code, render::ExitCode::kOk) << a.diags.format();
    for (std::size_t i = 0; i < a.buffers().planes().size(); ++i) {
        EXPECT_EQ(a.buffers().planes()[i].labels, b.buffers().planes()[i].labels);
        EXPECT_EQ(a.buffers().planes()[i].values, b.buffers().planes()[i].values);
        EXPECT_EQ(b.buffers().planes()[i].labels, c.buffers().planes()[i].labels);
    }
}

// Labels 2^24+1 and 2^32−1 through every registered format that holds labels, exactly.
TEST(Hard, LargeLabelsSurviveEveryLabelFormat) {
    int formats = 0;
    for (const output::FormatDesc& f : output::formats()) {
        if (!f.read || !output::accepts(f, fb::DataTypeId::kTag)) continue;
        ++formats;
        fb::TypedImage im;
        im.allocate(fb::DataTypeId::kTag, 3, 2);
        const std::uint32_t labels[6] = {16777217u, 4294967295u, 0u, 16777216u, 1u, 4294967294u};
        for (int i = 0; i < 6; ++i)
            im.set_uint(i % 3, i / 3, 0, labels[i]);
        output::ByteSink sink;
        ASSERT_TRUE(f.write(im, {}, sink)) << f.keyword << ": " << sink.error();
        std::string error;
        const auto back = f.read(sink.bytes(), "memory", error);
        ASSERT_TRUE(back) << f.keyword << ": " << error;
        for (int i = 0; i < 6; ++i)
            EXPECT_EQ(back->uint_at(i % 3, i / 3, 0), labels[i]) << f.keyword;
    }
    EXPECT_GE(formats, 1);
}

// NaN and Inf from shading stay in float buffers and never reach an integer file: NaN -> 0,
// +Inf -> the maximum.
TEST(Hard, NanAndInfFromShadingAreContainedAtConversion) {
    const std::string scene =
        "options \"opt\"\n  samples 0 0\n  colorclip raw\nend options\n" +
        test::camera("  output \"rgba_fp\" \"null\" \"c\"\n", 8, 8) +
        "light \"l\" \"mib_light_infinite\" ( \"color\" 3e38 3e38 3e38 ) direction 0 0 -1 end "
        "light\n"
        "instance \"l_i\" \"l\" end instance\n"
        // diffuse 3e38 × light 3e38 overflows to +Inf; the ambient term adds -3e38·3e38 = -Inf
        // to the blue channel, where +Inf - Inf is NaN.
        "material \"m\" \"mib_illum_lambert\" ( \"diffuse\" 3e38 3e38 3e38, \"ambience\" 1 1 3e38, "
        "\"ambient\" 0 0 -3e38 ) end material\n" +
        test::square("p", -2, 9) +
        "instance \"p_i\" \"p\" material \"m\" end instance\n"
        "instgroup \"root\" \"cam_i\" \"l_i\" \"p_i\" end instgroup\nrender \"root\" \"cam_i\" "
        "\"opt\"\n";
    const test::Rendered r = test::render_text(scene);
    ASSERT_EQ(r.code, render::ExitCode::kOk) << r.diags.format();
    const fb::Plane* rgba = r.buffers().find(BufferId::kRgba, Interp::kInterpolate);
    EXPECT_TRUE(std::isinf(rgba->values[0]));
    EXPECT_TRUE(std::isnan(rgba->values[2]));
    std::string error;
    for (fb::DataTypeId t : {fb::DataTypeId::kRgba, fb::DataTypeId::kRgba16}) {
        const auto im =
            fb::convert(*rgba, 8, 8, t, {fb::ColorClip::kRaw, true, 1, false, false}, error);
        ASSERT_TRUE(im) << error;
        const std::uint32_t max = t == fb::DataTypeId::kRgba ? 255 : 65535;
        EXPECT_EQ(im->uint_at(3, 3, 0), max);  // +Inf
        EXPECT_EQ(im->uint_at(3, 3, 2), 0u);   // NaN
    }
}

// Very bright colour (1e5) through 8-bit, 16-bit, half and RGBE: 8/16-bit clip to the
// maximum, half overflows to +Inf (its largest finite value is 65504), RGBE keeps it within
// 2^-7 relative.
TEST(Hard, VeryBrightValuesThroughEveryPrecision) {
    fb::Plane p;
    p.buffer = BufferId::kRgba;
    p.components = 4;
    p.values = {1e5f, 0.5f, 60001.0f, 1.0f};
    std::string error;
    const fb::ConvertOptions raw{fb::ColorClip::kRaw, true, 1, false, false};
    EXPECT_EQ(fb::convert(p, 1, 1, fb::DataTypeId::kRgba, raw, error)->uint_at(0, 0, 0), 255u);
    EXPECT_EQ(fb::convert(p, 1, 1, fb::DataTypeId::kRgba16, raw, error)->uint_at(0, 0, 0), 65535u);
    const auto h = fb::convert(p, 1, 1, fb::DataTypeId::kRgbaH, raw, error);
    EXPECT_TRUE(std::isinf(h->float_at(0, 0, 0)));
    EXPECT_EQ(h->float_at(0, 0, 2), 60000.0f);  // the nearest half (they are 32 apart there)
    const auto e = fb::convert(p, 1, 1, fb::DataTypeId::kRgbe, raw, error);
    std::uint8_t bytes[4];
    float back[3];
    for (int c = 0; c < 4; ++c)
        bytes[c] = static_cast<std::uint8_t>(e->uint_at(0, 0, c));
    fb::rgbe_decode(bytes, back);
    EXPECT_NEAR(back[0], 1e5, 1e5 * std::ldexp(1.0, -7));
}

// Filters with negative lobes ring on a black/white edge: the float result may leave 0..1 but
// stays finite, and integer files clip it.
TEST(Hard, NegativeLobesOnHighContrastEdgesStayFinite) {
    for (const char* filter : {"mitchell 4 4", "lanczos 4 4"}) {
        const std::string scene = "options \"opt\"\n  samples 2 2\n  jitter 0\n  filter " +
                                  std::string(filter) + "\nend options\n" +
                                  test::camera("  output \"+rgba\" \"null\" \"c\"\n", 32, 8) +
                                  "material \"w\" \"mib_illum_lambert\" ( \"ambience\" 1 1 1, "
                                  "\"ambient\" 10 10 10, \"diffuse\" 0 0 0 ) end material\n"
                                  "object \"half\" group -10 -10 -2  0.01 -10 -2  0.01 10 -2  -10 "
                                  "10 -2 v 0 v 1 v 2 v 3 c 0 1 2 3 end group end object\n"
                                  "instance \"half_i\" \"half\" material \"w\" end instance\n"
                                  "instgroup \"root\" \"cam_i\" \"half_i\" end instgroup\nrender "
                                  "\"root\" \"cam_i\" \"opt\"\n";
        const test::Rendered r = test::render_text(scene);
        ASSERT_EQ(r.code, render::ExitCode::kOk) << r.diags.format();
        const fb::Plane* rgba = r.buffers().find(BufferId::kRgba, Interp::kInterpolate);
        float lo = 0, hi = 0;
        for (float v : rgba->values) {
            ASSERT_TRUE(std::isfinite(v)) << filter;
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        EXPECT_LT(lo, 0.0f) << filter;  // the ringing is really there ...
        std::string error;
        const auto im = fb::convert(*rgba, 32, 8, fb::DataTypeId::kRgba, {}, error);
        ASSERT_TRUE(im) << error;  // ... and clipped in the 8-bit file
        for (std::size_t i = 0; i < im->bytes.size(); ++i)
            EXPECT_LE(im->bytes[i], 255);
    }
}

// Motion of 1e4 pixels in one frame: motion vectors of that size come out exactly and the
// blurred render stays finite.
TEST(Hard, MotionOfTenThousandPixels) {
    // At depth 2 a world unit is 16 pixels (32 pixels over a film of 1, focal 1): 625 units
    // are 10000 pixels.
    const std::string scene =
        "options \"opt\"\n  samples 1 1\n  motion on\n  shutter 0 1\n  frame buffer 0 "
        "\"-rgb_fp\"\nend options\n" +
        test::camera(
            "  output \"+rgba\" \"null\" \"c\"\n  output \"-m\" \"null\" \"m\"\n"
            "  output \"fb0\" \"motion_vectors\" ()\n  output \"fb0\" \"null\" \"v\"\n") +
        test::square("s", -2, 300, "tag 1") +
        "instance \"s_i\" \"s\" transform 1 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1\n"
        "  motion transform 1 0 0 0  0 1 0 0  0 0 1 0  -625 0 0 1 end instance\n"
        "instgroup \"root\" \"cam_i\" \"s_i\" end instgroup\nrender \"root\" \"cam_i\" \"opt\"\n";
    const test::Rendered r = test::render_text(scene);
    ASSERT_EQ(r.code, render::ExitCode::kOk) << r.diags.format();
    EXPECT_NEAR(at(r.buffers(), BufferId::kM, Interp::kLast, 16, 16, 0), 625.0f, 1e-3f);
    const fb::Plane* v = r.buffers().find(fb::user_buffer(0), Interp::kLast);
    EXPECT_NEAR(v->values[v->index(32, 16, 16)], 10000.0f, 0.05f);
    for (float f : r.buffers().find(BufferId::kRgba, Interp::kInterpolate)->values)
        EXPECT_TRUE(std::isfinite(f));
}

// 1×1 and 65535×1 images render at every sampling level and write a ct file.
TEST(Hard, OnePixelAndVeryWideImages) {
    for (const auto& [w, h] : {std::pair{1, 1}, std::pair{65535, 1}}) {
        for (const char* samples : {"-2 0", "0 2"}) {
            test::TempDir dir;
            const std::string scene =
                "options \"opt\"\n  samples " + std::string(samples) + "\nend options\n" +
                test::camera(
                    "  output \"+rgba\" \"ct\" \"a.ct\"\n  output \"-z\" \"zt\" \"a.zt\"\n", w, h) +
                test::square("s", -2, 1e4, "tag 1") +
                "instance \"s_i\" \"s\" end instance\n"
                "instgroup \"root\" \"cam_i\" \"s_i\" end instgroup\n"
                "render \"root\" \"cam_i\" \"opt\"\n";
            const test::Rendered r = test::render_text_in(dir, scene);
            ASSERT_EQ(r.code, render::ExitCode::kOk) << w << "x" << h << " " << samples << "\n"
                                                     << r.diags.format();
            EXPECT_EQ(test::read_bytes(dir / "a.ct").size(), 8u + 4u * w * h);
            EXPECT_NEAR(at(r.buffers(), BufferId::kZ, Interp::kLast, w - 1, 0), 2.0f, 1e-5f);
        }
    }
}

}  // namespace
}  // namespace fbtrace
