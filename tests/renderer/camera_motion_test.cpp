// A moving camera (a motion transform on the camera instance): rays at time t leave the camera
// at time t, and motion vectors hold the motion relative to the camera — analytic scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "renderer/session.h"
#include "tests/support/render_support.h"

namespace fbtrace::render {
namespace {

using fb::BufferId;
using fb::Interp;
using test::at;
using test::label_at;
using test::render_text;
using test::Rendered;
using test::square;

constexpr int kSize = 32;

// The camera "cam" (focal 1, aperture 1, 32 × 32) and its instance "cam_i", whose instance
// lines (`transform …`, `motion transform …`) are `placement`.
std::string camera_with(const std::string& outputs, const std::string& placement,
                        const std::string& camera_lines = "") {
    return "camera \"cam\"\n" + outputs + camera_lines +
           "  focal 1\n  aperture 1\n  aspect 1\n  resolution 32 32\nend camera\n"
           "instance \"cam_i\" \"cam\"\n" +
           placement + "end instance\n";
}

// world -> camera of a camera at world (x, 0, 0) turned about Y by `a` radians (its −Z axis
// turning towards −X for a > 0), as an instance line. camera_from_world = R(−a) · T(−x); the
// file's rows are that matrix's columns (row vectors, p' = p · M).
std::string placed(const char* keyword, double x, double a) {
    const double c = std::cos(a), s = std::sin(a);
    auto n = [](double v) { return std::to_string(v); };
    return std::string("  ") + keyword + " " + n(c) + " 0 " + n(s) + " 0  0 1 0 0  " + n(-s) +
           " 0 " + n(c) + " 0  " + n(-x * c) + " 0 " + n(-x * s) + " 1\n";
}

std::string translated(const char* keyword, double x) {
    return placed(keyword, x, 0.0);
}

std::string turned(const char* keyword, double a) {
    return placed(keyword, 0.0, a);
}

const char* kWhite =
    "material \"white\" \"mib_illum_lambert\" ( \"ambient\" 1 1 1, \"ambience\" 1 1 1, "
    "\"diffuse\" 0 0 0 ) end material\n";

// The half plane x < 0 at depth 2, white, tag 7.
const char* kHalfPlane =
    "object \"half\" tag 7\n  group\n    -10 -10 -2  0 -10 -2  0 10 -2  -10 10 -2\n"
    "    v 0 v 1 v 2 v 3\n    c 0 1 2 3\n  end group\nend object\n"
    "instance \"half_i\" \"half\" material \"white\" end instance\n";

std::string scene(const std::string& options, const std::string& cam, const std::string& world,
                  const std::string& members) {
    return "options \"opt\"\n" + options + "end options\n" + cam + kWhite + world +
           "instgroup \"root\" \"cam_i\" " + members +
           " end instgroup\nrender \"root\" \"cam_i\" \"opt\"\n";
}

TEST(CameraMotion, StaticGeometryMovesAgainstTheCamera) {
    // The camera moves by +0.5 in x; the wall does not move, so relative to the camera it
    // moves by −0.5 in x. The card moves with the camera, so relative to it, not at all.
    const std::string world = square("wall", -2, 10) +
                              "instance \"wall_i\" \"wall\" end instance\n" +
                              square("card", -1, 0.1, "tag 3") + "instance \"card_i\" \"card\"\n" +
                              translated("motion transform", 0.5) + "end instance\n";
    const std::string s =
        scene("  samples 0 0\n  motion on\n",
              camera_with("  output \"-m\" \"null\" \"m\"\n  output \"+m\" \"null\" \"m\"\n"
                          "  output \"tag\" \"null\" \"t\"\n",
                          translated("motion transform", 0.5)),
              world, "\"wall_i\" \"card_i\"");
    Rendered r = render_text(s);
    ASSERT_EQ(r.code, ExitCode::kOk) << r.diags.format();
    const auto& set = r.buffers();
    int card = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const bool on_card = label_at(set, BufferId::kTag, Interp::kLast, x, y) == 3u;
            card += on_card;
            for (Interp mode : {Interp::kLast, Interp::kInterpolate}) {
                EXPECT_NEAR(at(set, BufferId::kM, mode, x, y, 0), on_card ? 0.0f : -0.5f, 1e-6f)
                    << x << " " << y;
                EXPECT_NEAR(at(set, BufferId::kM, mode, x, y, 1), 0.0f, 1e-6f);
                EXPECT_NEAR(at(set, BufferId::kM, mode, x, y, 2), 0.0f, 1e-6f);
            }
        }
    EXPECT_GT(card, 16);  // the card (0.2 wide at depth 1) covers about 6 × 6 pixels
}

TEST(CameraMotion, MotionVectorsShaderGivesTheRasterDisplacement) {
    const std::string options =
        "  samples 0 0\n  motion on\n  frame buffer 0 \"-rgb_fp\"\nend options\n";
    const std::string outputs =
        "  output \"-z\" \"null\" \"z\"\n  output \"-m\" \"null\" \"m\"\n"
        "  output \"fb0\" \"motion_vectors\" ( )\n"
        "  output \"fb0\" \"null\" \"v\"\n";
    auto vectors = [&](const std::string& placement) {
        return "options \"opt\"\n" + options + camera_with(outputs, placement) +
               square("wall", -2, 10) +
               "instance \"wall_i\" \"wall\" end instance\n"
               "instgroup \"root\" \"cam_i\" \"wall_i\" end instgroup\n"
               "render \"root\" \"cam_i\" \"opt\"\n";
    };
    auto fb0 = [](const fb::FrameBufferSet& set, int x, int y, int c) {
        const fb::Plane* p = set.find(fb::user_buffer(0), Interp::kLast);
        return p->values[p->index(set.width(), x, y) + static_cast<std::size_t>(c)];
    };

    // Sideways by 0.5 at depth 2: film 0.25, 8 pixels to the left, everywhere.
    Rendered moved = render_text(vectors(translated("motion transform", 0.5)));
    ASSERT_EQ(moved.code, ExitCode::kOk) << moved.diags.format();
    for (int y = 0; y < kSize; y += 3)
        for (int x = 0; x < kSize; x += 3) {
            EXPECT_NEAR(fb0(moved.buffers(), x, y, 0), -8.0f, 1e-3f);
            EXPECT_NEAR(fb0(moved.buffers(), x, y, 1), 0.0f, 1e-3f);
        }

    // Turned by 0.2 rad: each pixel's wall point, projected by the camera at time 1.
    const double a = 0.2;
    Rendered turning = render_text(vectors(turned("motion transform", a)));
    ASSERT_EQ(turning.code, ExitCode::kOk) << turning.diags.format();
    for (int y = 0; y < kSize; y += 3)
        for (int x = 0; x < kSize; x += 3) {
            const double fx = (x + 0.5) / kSize - 0.5, fy = (y + 0.5) / kSize - 0.5;
            const double px = 2 * fx, py = 2 * fy, pz = -2;  // the wall point at time 0
            // camera_from_world(1) = R(−a): x' = cos·x − sin·z, z' = sin·x + cos·z.
            const double qx = std::cos(a) * px - std::sin(a) * pz;
            const double qz = std::sin(a) * px + std::cos(a) * pz;
            const double rx = (qx / -qz + 0.5) * kSize, ry = (py / -qz + 0.5) * kSize;
            EXPECT_NEAR(fb0(turning.buffers(), x, y, 0), rx - (x + 0.5), 2e-3) << x << " " << y;
            EXPECT_NEAR(fb0(turning.buffers(), x, y, 1), ry - (y + 0.5), 2e-3) << x << " " << y;
        }
}

// Mean red of column c over all rows of the resolved colour.
double column_mean(const fb::FrameBufferSet& set, int c) {
    double sum = 0;
    for (int y = 0; y < kSize; ++y)
        sum += at(set, BufferId::kRgba, Interp::kInterpolate, c, y, 0);
    return sum / kSize;
}

TEST(CameraMotion, MovingCameraBlursAStaticScene) {
    const std::string options = "  samples 3 3\n  motion on\n  shutter 0 1\n";
    const std::string outputs = "  output \"+rgba_fp\" \"null\" \"c\"\n";
    Rendered still =
        render_text(scene(options, camera_with(outputs, ""), kHalfPlane, "\"half_i\""));
    Rendered moving =
        render_text(scene(options, camera_with(outputs, translated("motion transform", 0.5)),
                          kHalfPlane, "\"half_i\""));
    ASSERT_EQ(still.code, ExitCode::kOk) << still.diags.format();
    ASSERT_EQ(moving.code, ExitCode::kOk) << moving.diags.format();
    // Still: the edge lies on the border between columns 15 and 16, every pixel is 0 or 1.
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x)
            EXPECT_EQ(at(still.buffers(), BufferId::kRgba, Interp::kInterpolate, x, y, 0),
                      x < 16 ? 1.0f : 0.0f);
    // Moving: the edge sweeps from raster x 16 at time 0 to x 8 at time 1, so column c is
    // white for the fraction clamp((15.5 − c) / 8) of the shutter.
    int blurred = 0;
    for (int c = 0; c < kSize; ++c) {
        const double expected = std::clamp((15.5 - c) / 8.0, 0.0, 1.0);
        const double mean = column_mean(moving.buffers(), c);
        if (expected == 0.0 || expected == 1.0)
            EXPECT_EQ(mean, expected) << c;
        else
            EXPECT_NEAR(mean, expected, 0.05) << c;
        blurred += mean > 0.02 && mean < 0.98;
    }
    EXPECT_EQ(blurred, 8);
}

TEST(CameraMotion, RaysAtTimeOneLeaveTheCameraAtTheEnd) {
    // All samples at time 1 (shutter 1 1): the moving camera sees what a camera standing at
    // its end position sees, bit for bit — perspective and orthographic.
    const std::string options = "  samples 1 1\n  jitter 1\n  motion on\n  shutter 1 1\n";
    const std::string outputs =
        "  output \"+rgba_fp\" \"null\" \"c\"\n  output \"-z\" \"null\" \"z\"\n"
        "  output \"-tag\" \"null\" \"t\"\n";
    const std::string world = std::string(kHalfPlane) + square("card", -1, 0.1, "tag 3") +
                              "instance \"card_i\" \"card\" material \"white\" end instance\n";
    for (const std::string lens : {"", "  focal infinity\n"}) {
        // Moving: from the origin to (0.3, 0, 0), turned by 0.1 rad.
        const std::string end = placed("motion transform", 0.3, 0.1);
        const std::string still_placement = placed("transform", 0.3, 0.1);
        Rendered moving = render_text(
            scene(options, camera_with(outputs, end, lens), world, "\"half_i\" \"card_i\""));
        Rendered still = render_text(scene(options, camera_with(outputs, still_placement, lens),
                                           world, "\"half_i\" \"card_i\""));
        ASSERT_EQ(moving.code, ExitCode::kOk) << moving.diags.format();
        ASSERT_EQ(still.code, ExitCode::kOk) << still.diags.format();
        test::expect_same_planes(moving.buffers(), still.buffers(), lens);
        const auto& pm = moving.buffers().planes();
        // And the moving camera's image differs from its start (identity) position.
        Rendered start = render_text(
            scene(options, camera_with(outputs, "", lens), world, "\"half_i\" \"card_i\""));
        ASSERT_EQ(start.code, ExitCode::kOk);
        EXPECT_NE(start.buffers().planes()[0].values, pm[0].values);
    }
}

TEST(CameraMotion, ACameraThatDoesNotMoveRendersAsToday) {
    // A moving object and blur, so that time matters; the camera's motion transform either
    // equals its transform, or moves it with motion off: the buffers are those of a camera
    // without a motion transform.
    const std::string outputs =
        "  output \"+rgba_fp\" \"null\" \"c\"\n  output \"-z\" \"null\" \"z\"\n"
        "  output \"-m\" \"null\" \"m\"\n  output \"+m\" \"null\" \"m\"\n"
        "  output \"-tag\" \"null\" \"t\"\n";
    const std::string world = std::string(kHalfPlane) + square("card", -1, 0.1, "tag 3") +
                              "instance \"card_i\" \"card\" material \"white\"\n" +
                              translated("motion transform", 0.2) + "end instance\n";
    auto same = [&](const std::string& options, const std::string& placement) {
        Rendered plain =
            render_text(scene(options, camera_with(outputs, translated("transform", 0.1)), world,
                              "\"half_i\" \"card_i\""));
        Rendered other = render_text(
            scene(options, camera_with(outputs, translated("transform", 0.1) + placement), world,
                  "\"half_i\" \"card_i\""));
        ASSERT_EQ(plain.code, ExitCode::kOk) << plain.diags.format();
        ASSERT_EQ(other.code, ExitCode::kOk) << other.diags.format();
        test::expect_same_planes(plain.buffers(), other.buffers(), placement);
    };
    same("  samples 1 2\n  jitter 1\n  motion on\n  shutter 0 1\n",
         translated("motion transform", 0.1));
    same("  samples 1 2\n  jitter 1\n  motion off\n  shutter 0 1\n",
         translated("motion transform", 0.6));
}

}  // namespace
}  // namespace fbtrace::render
