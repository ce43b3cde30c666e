// Tests of the precision a frame buffer holds (SPEC.md §1): 8- and 16-bit buffers keep
// clamped, quantized values, half buffers half floats, float buffers everything.
#include "framebuffers/buffer_precision.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "framebuffers/half.h"

namespace fbtrace::fb {
namespace {

Plane plane(BufferId b, int components, Precision p, std::vector<float> values) {
    Plane out;
    out.buffer = b;
    out.components = components;
    out.precision = p;
    out.values.assign(values.begin(), values.end());
    return out;
}

TEST(BufferPrecision, TheHeldTypeFollowsThePlanAndTheDeclaration) {
    UserBufferDecls user{};
    user[0] = {true, DataTypeId::kRgba16, Interp::kInterpolate, UserContent::kMaterial};
    user[1] = {true, DataTypeId::kZ, Interp::kLast, UserContent::kP};
    user[2] = {true, DataTypeId::kA, Interp::kInterpolate, UserContent::kShadow};
    EXPECT_EQ(held_type(plane(BufferId::kRgba, 4, Precision::k8, {}), user), DataTypeId::kRgba);
    EXPECT_EQ(held_type(plane(BufferId::kRgba, 4, Precision::k16, {}), user), DataTypeId::kRgba16);
    EXPECT_EQ(held_type(plane(BufferId::kRgba, 4, Precision::kHalf, {}), user), DataTypeId::kRgbaH);
    EXPECT_EQ(held_type(plane(BufferId::kRgba, 4, Precision::kFloat, {}), user), std::nullopt);
    EXPECT_EQ(held_type(plane(BufferId::kZ, 1, Precision::kFloat, {}), user), std::nullopt);
    EXPECT_EQ(held_type(plane(BufferId::kFb0, 4, Precision::k16, {}), user), DataTypeId::kRgba16);
    EXPECT_EQ(held_type(plane(BufferId::kFb1, 1, Precision::kFloat, {}), user), std::nullopt);
    EXPECT_EQ(held_type(plane(BufferId::kFb2, 1, Precision::k8, {}), user), DataTypeId::kA);
}

TEST(BufferPrecision, EightBitsClampAndQuantizeOnce) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    Plane p = plane(BufferId::kRgba, 4, Precision::k8,
                    {2.0f, 0.5f, -1.0f, 1.0f, 0.3f, 0.2f, 0.1f, 0.25f, nan, 0.0f, 0.0f, 0.0f});
    const UserBufferDecls user{};
    hold_precision(p, 3, 1, user, ConvertOptions{});
    EXPECT_EQ(p.values[0], 1.0f);             // clamped
    EXPECT_EQ(p.values[1], 128.0f / 255.0f);  // 127.5 rounds up
    EXPECT_EQ(p.values[2], 0.0f);
    // colorclip rgb: alpha is raised to max(R, G, B) = 0.3
    EXPECT_EQ(p.values[7], std::round(0.3f * 255.0f) / 255.0f);
    EXPECT_EQ(p.values[8], 0.0f);  // NaN never survives an integer buffer
    // Holding again changes nothing: the values are those of the buffer.
    const std::vector<float> once(p.values.begin(), p.values.end());
    hold_precision(p, 3, 1, user, ConvertOptions{});
    EXPECT_EQ(std::vector<float>(p.values.begin(), p.values.end()), once);
}

TEST(BufferPrecision, DesaturateAndGammaAreTheFilesNotTheBuffers) {
    ConvertOptions o;
    o.desaturate = true;
    o.gamma = 2.2f;  // applied when a file is written, never to the buffer
    o.dither = true;
    Plane p = plane(BufferId::kRgba, 4, Precision::k16, {2.0f, 1.0f, 0.5f, 1.0f});
    hold_precision(p, 1, 1, UserBufferDecls{}, o);
    EXPECT_EQ(p.values[0], 1.0f);
    EXPECT_EQ(p.values[1], 32768.0f / 65535.0f);  // 0.5 after the hue-keeping scale
    EXPECT_EQ(p.values[2], 16384.0f / 65535.0f);
}

TEST(BufferPrecision, HalfBuffersRoundToHalfAndKeepHighValues) {
    Plane p = plane(BufferId::kRgba, 4, Precision::kHalf, {3.14159f, 1e-3f, 100.0f, 1.0f});
    hold_precision(p, 1, 1, UserBufferDecls{}, ConvertOptions{});
    EXPECT_EQ(p.values[0], half_to_float(float_to_half(3.14159f)));
    EXPECT_EQ(p.values[2], 100.0f);
    EXPECT_NE(p.values[0], 3.14159f);
}

TEST(BufferPrecision, FloatPlanesAreLeftAsTheyAre) {
    Plane p = plane(BufferId::kRgba, 4, Precision::kFloat, {2.5f, -1.0f, 0.3f, 1.0f});
    hold_precision(p, 1, 1, UserBufferDecls{}, ConvertOptions{});
    EXPECT_EQ(p.values[0], 2.5f);
    EXPECT_EQ(p.values[1], -1.0f);
    Plane z = plane(BufferId::kZ, 1, Precision::k8, {12.345f});  // depth is always float
    hold_precision(z, 1, 1, UserBufferDecls{}, ConvertOptions{});
    EXPECT_EQ(z.values[0], 12.345f);
}

}  // namespace
}  // namespace fbtrace::fb
