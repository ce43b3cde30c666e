// The built-in output shaders on synthetic buffers, through the C ABI as fbtrace calls them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "output/shader_registry.h"

namespace fbtrace::output {
namespace {

constexpr int kW = 16, kH = 16;

// A frame of float/uint32 buffers the test fills, viewed as FbImages.
struct Frame {
    std::vector<float> rgba = std::vector<float>(kW * kH * 4, 0.0f);
    std::vector<float> z = std::vector<float>(kW * kH, 0.0f);
    std::vector<float> n = std::vector<float>(kW * kH * 3, 0.0f);
    std::vector<float> m = std::vector<float>(kW * kH * 3, 0.0f);
    std::vector<std::uint32_t> tag = std::vector<std::uint32_t>(kW * kH, 0u);
    std::vector<float> coverage = std::vector<float>(kW * kH, 0.0f);
    std::vector<float> user = std::vector<float>(kW * kH * 4, 0.0f);
    std::vector<FbImage> images;
    std::vector<int32_t> targets;

    FbImages view(const std::vector<int32_t>& target_kinds) {
        images.clear();
        auto add = [&](int32_t kind, int32_t interp, void* data, int comps, bool integer) {
            FbImage im{};
            im.kind = kind;
            im.interpolate = interp;
            im.component = integer ? FB_COMPONENT_UINT32 : FB_COMPONENT_FLOAT32;
            im.components = comps;
            im.width = kW;
            im.height = kH;
            im.pixel_stride = comps * 4;
            im.row_stride = im.pixel_stride * kW;
            im.data = data;
            images.push_back(im);
        };
        add(FB_BUFFER_RGBA, 1, rgba.data(), 4, false);
        add(FB_BUFFER_Z, 0, z.data(), 1, false);
        add(FB_BUFFER_N, 0, n.data(), 3, false);
        add(FB_BUFFER_M, 0, m.data(), 3, false);
        add(FB_BUFFER_TAG, 0, tag.data(), 1, true);
        add(FB_BUFFER_COVERAGE, 0, coverage.data(), 1, false);
        add(FB_BUFFER_USER0 + 2, 0, user.data(), 4, false);
        targets.clear();
        for (int32_t k : target_kinds)
            for (std::size_t i = 0; i < images.size(); ++i)
                if (images[i].kind == k) targets.push_back(static_cast<int32_t>(i));
        return FbImages{static_cast<int32_t>(images.size()), images.data(),
                        static_cast<int32_t>(targets.size()), targets.data()};
    }
    float* px(int x, int y) { return &rgba[(y * kW + x) * 4]; }
};

// A camera at the origin looking down −Z: focal 1, aperture 1, 16×16 pixels.
FbCamera camera() {
    FbCamera c{};
    for (int i = 0; i < 4; ++i)
        c.world_from_camera[i * 5] = c.camera_from_world[i * 5] = 1.0;
    c.focal = 1;
    c.aperture = 1;
    c.aspect = 1;
    c.width = kW;
    c.height = kH;
    return c;
}

struct Messages {
    std::vector<std::string> errors;
};
void report(void* context, int32_t severity, const char* message) {
    if (severity >= FB_SEVERITY_ERROR) static_cast<Messages*>(context)->errors.push_back(message);
}
int32_t no_abort(void*) {
    return 0;
}

// Runs built-in `name` with its defaults overridden by `values` (strings in `strings`).
int32_t run(const std::string& name, Frame& f, const std::vector<int32_t>& targets,
            const std::map<std::string, std::vector<double>>& values = {},
            const std::map<std::string, std::string>& strings = {}, Messages* messages = nullptr) {
    static ShaderRegistry registry;
    const ShaderEntry* e = registry.find(name);
    EXPECT_NE(e, nullptr) << name;
    if (!e) return FB_STATUS_ERROR;
    std::vector<FbParam> params;
    for (int32_t i = 0; i < e->desc->param_count; ++i) {
        const FbParamDecl& d = e->desc->params[i];
        FbParam p{};
        p.name = d.name;
        p.type = d.type;
        for (int k = 0; k < FB_PARAM_MAX_VALUES; ++k)
            p.values[k] = d.defaults[k];
        p.count = d.type == FB_PARAM_INTEGER_ARRAY ? d.default_count : 4;
        p.string = d.default_string ? d.default_string : "";
        if (auto it = values.find(d.name); it != values.end()) {
            for (std::size_t k = 0; k < it->second.size(); ++k)
                p.values[k] = it->second[k];
            p.count = static_cast<int32_t>(it->second.size());
        }
        if (auto it = strings.find(d.name); it != strings.end()) p.string = it->second.c_str();
        params.push_back(p);
    }
    const FbParams fp{static_cast<int32_t>(params.size()), params.data()};
    Messages local;
    const FbCamera cam = camera();
    FbHost host{FB_SHADER_ABI_VERSION, messages ? messages : &local, report, no_abort, &cam, 1};
    FbImages images = f.view(targets);
    return e->desc->run(&host, &images, &fp);
}

void fill(Frame& f, float v, float z) {
    for (int i = 0; i < kW * kH; ++i) {
        for (int c = 0; c < 3; ++c)
            f.rgba[i * 4 + c] = v;
        f.rgba[i * 4 + 3] = 1;
        f.z[i] = z;
    }
}

TEST(BuiltinShaders, DepthFadeFadesBetweenNearAndFarAndTreatsNoHitAsFar) {
    Frame f;
    fill(f, 0.8f, 0);
    f.z[0] = 1;   // nearer than tnear: unchanged
    f.z[1] = 6;   // halfway
    f.z[2] = 20;  // beyond tfar: gone; z[3] = 0 no hit: gone
    ASSERT_EQ(run("depth_fade", f, {}, {{"tnear", {2}}, {"tfar", {10}}}), FB_STATUS_OK);
    EXPECT_FLOAT_EQ(f.rgba[0 * 4 + 3], 1.0f);
    EXPECT_FLOAT_EQ(f.rgba[1 * 4 + 0], 0.4f);
    EXPECT_FLOAT_EQ(f.rgba[1 * 4 + 3], 0.5f);
    EXPECT_FLOAT_EQ(f.rgba[2 * 4 + 3], 0.0f);
    EXPECT_FLOAT_EQ(f.rgba[3 * 4 + 3], 0.0f);
    Messages msgs;
    EXPECT_EQ(run("depth_fade", f, {}, {{"tnear", {5}}, {"tfar", {5}}}, {}, &msgs),
              FB_STATUS_ERROR);
    ASSERT_EQ(msgs.errors.size(), 1u);
}

TEST(BuiltinShaders, GlowAddsTheBlurredBrightPassBack) {
    Frame f;
    fill(f, 0.2f, 5);
    f.px(8, 8)[0] = f.px(8, 8)[1] = f.px(8, 8)[2] = 3.0f;  // 2 above the threshold
    ASSERT_EQ(run("glow", f, {}, {{"threshold", {1}}, {"radius", {2}}, {"intensity", {1}}}),
              FB_STATUS_OK);
    double added = 0;
    for (int i = 0; i < kW * kH; ++i)
        added += f.rgba[i * 4] - (i == 8 * kW + 8 ? 3.0 : 0.2);
    EXPECT_NEAR(added, 2.0, 1e-4);  // the kernel is normalised: all the excess comes back
    EXPECT_GT(f.px(9, 8)[0], 0.2f);
    EXPECT_FLOAT_EQ(f.px(0, 0)[0], 0.2f);  // far away: untouched
}

TEST(BuiltinShaders, DofKeepsTheFocusPlaneSharpAndBlursTheRest) {
    Frame f;
    fill(f, 0, 10);
    for (int y = 0; y < kH; ++y)
        f.px(4, y)[0] = 1;  // a line at the focus distance
    for (int y = 0; y < kH; ++y) {
        f.px(11, y)[1] = 1;  // a line far behind it
        f.z[y * kW + 11] = 100;
    }
    for (int y = 0; y < kH; ++y)
        f.z[y * kW + 4] = 10;
    ASSERT_EQ(run("dof", f, {},
                  {{"focus", {10}}, {"fstop", {1}}, {"focal_length", {2}}, {"max_coc", {8}}}),
              FB_STATUS_OK);
    EXPECT_FLOAT_EQ(f.px(4, 8)[0], 1.0f);  // in focus: its circle is under a pixel
    EXPECT_EQ(f.px(3, 8)[0], 0.0f);
    EXPECT_GT(f.px(12, 8)[1], 0.0f);  // out of focus: spread onto its neighbours ...
    EXPECT_GT(f.px(14, 8)[1], 0.0f);  // ... within its circle (radius 3.6 pixels)
    EXPECT_EQ(f.px(4, 8)[1], 0.0f);   // ... but not onto the sharp line
}

TEST(BuiltinShaders, MotionVectorsAreRasterOffsets) {
    Frame f;
    fill(f, 0, 2);
    // A world motion of 0.25 in x at depth 2: film 0.125, i.e. 2 pixels of 16.
    for (int i = 0; i < kW * kH; ++i)
        f.m[i * 3] = 0.25f;
    ASSERT_EQ(run("motion_vectors", f, {FB_BUFFER_USER0 + 2}), FB_STATUS_OK);
    EXPECT_NEAR(f.user[(5 * kW + 5) * 4 + 0], 2.0f, 1e-4f);
    EXPECT_NEAR(f.user[(5 * kW + 5) * 4 + 1], 0.0f, 1e-5f);
    ASSERT_EQ(run("motion_vectors", f, {FB_BUFFER_USER0 + 2}, {{"max_displace", {1.5}}}),
              FB_STATUS_OK);
    EXPECT_NEAR(f.user[(5 * kW + 5) * 4 + 0], 1.5f, 1e-5f);
    Messages msgs;
    EXPECT_EQ(run("motion_vectors", f, {}, {}, {}, &msgs), FB_STATUS_ERROR);  // no target
    EXPECT_FALSE(msgs.errors.empty());
}

// A grey background (depth `background_z`, 0 = no hit) and a 4×4 square of colour `rgba` at
// depth 2 over x 6..9, y 6..9, moving `shift` pixels along x over the whole interval (the test
// camera: a world motion of 0.125 at depth 2 is one pixel).
Frame moving_square(float background_z, const float rgba[4], double shift) {
    Frame f;
    fill(f, 0.25f, background_z);
    if (background_z == 0)
        for (int i = 0; i < kW * kH; ++i)
            f.rgba[i * 4 + 0] = f.rgba[i * 4 + 1] = f.rgba[i * 4 + 2] = f.rgba[i * 4 + 3] = 0;
    for (int y = 6; y < 10; ++y)
        for (int x = 6; x < 10; ++x) {
            std::copy(rgba, rgba + 4, f.px(x, y));
            f.z[y * kW + x] = 2;
            f.m[(y * kW + x) * 3] = static_cast<float>(0.125 * shift);
        }
    return f;
}

TEST(BuiltinShaders, MotionBlurSmearsAMovingSquareOverTheBackgroundBesideIt) {
    const float red[4] = {1, 0, 0, 1};
    Frame f = moving_square(10, red, 4);
    const std::vector<float> before = f.rgba;
    ASSERT_EQ(run("motion_blur", f, {}, {{"shutter", {1}}, {"steps", {9}}}), FB_STATUS_OK);
    auto same = [&](int x, int y) {
        for (int c = 0; c < 4; ++c)
            if (f.px(x, y)[c] != before[static_cast<std::size_t>((y * kW + x) * 4 + c)])
                return false;
        return true;
    };
    // Half the motion (2 pixels) each way: the background beside the silhouette along x turns
    // red, more so nearer the square ...
    for (int y = 6; y < 10; ++y)
        for (int x : {4, 5, 10, 11}) {
            EXPECT_GT(f.px(x, y)[0], 0.25f) << x << "," << y;
            EXPECT_LT(f.px(x, y)[1], 0.25f) << x << "," << y;
        }
    EXPECT_GT(f.px(5, 7)[0], f.px(4, 7)[0]);
    EXPECT_GT(f.px(10, 7)[0], f.px(11, 7)[0]);
    EXPECT_FLOAT_EQ(f.px(5, 7)[0], f.px(10, 7)[0]);  // symmetric: centred on the pixel's time
    // ... while pixels beyond the splat's reach (half the motion plus a pixel: x < 3, x > 12)
    // and those above and below the square keep their bytes.
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            if (x < 3 || x > 12 || y < 6 || y > 9) {
                EXPECT_TRUE(same(x, y)) << x << "," << y;
            }
    EXPECT_FLOAT_EQ(f.px(7, 7)[0], 1.0f);  // the square keeps its colour
}

TEST(BuiltinShaders, MotionBlurDoesNotSmearOverStaticThingsInFront) {
    const float red[4] = {1, 0, 0, 1};
    Frame f = moving_square(10, red, 6);
    for (int y = 0; y < kH; ++y)  // a static wall at depth 1 right of the square
        for (int x = 10; x < kW; ++x) {
            f.px(x, y)[1] = 0.75f;
            f.z[y * kW + x] = 1;
        }
    const std::vector<float> before = f.rgba;
    ASSERT_EQ(run("motion_blur", f, {}, {{"shutter", {1}}, {"steps", {13}}}), FB_STATUS_OK);
    for (int y = 0; y < kH; ++y)
        for (int x = 10; x < kW; ++x)
            for (int c = 0; c < 4; ++c)
                EXPECT_EQ(f.px(x, y)[c], before[static_cast<std::size_t>((y * kW + x) * 4 + c)])
                    << x << "," << y;
    EXPECT_GT(f.px(4, 7)[0], 0.25f);  // the background on the other side is smeared over
}

TEST(BuiltinShaders, MotionBlurLeavesAStillFrameUnchanged) {
    Frame f;
    for (int i = 0; i < kW * kH; ++i) {
        for (int c = 0; c < 4; ++c)
            f.rgba[static_cast<std::size_t>(i * 4 + c)] = static_cast<float>((i * 7 + c) % 13) / 3;
        f.z[static_cast<std::size_t>(i)] = static_cast<float>(i % 5);  // hits and no hits
    }
    const std::vector<float> before = f.rgba;
    ASSERT_EQ(run("motion_blur", f, {}, {{"shutter", {1}}}), FB_STATUS_OK);
    EXPECT_EQ(f.rgba, before);
    // Motion on pixels without a hit is no motion either.
    for (int i = 0; i < kW * kH; ++i)
        if (f.z[static_cast<std::size_t>(i)] == 0) f.m[static_cast<std::size_t>(i) * 3] = 1;
    ASSERT_EQ(run("motion_blur", f, {}, {{"shutter", {1}}}), FB_STATUS_OK);
    EXPECT_EQ(f.rgba, before);
}

TEST(BuiltinShaders, MotionBlurSendsTheSplatLeavingTheSquareOntoTheBackground) {
    // Over black without hits, a uniform square keeps its colour (it covers itself or shows
    // itself through the remainder) and the background receives exactly the weight the
    // splats carry out of the silhouette. A 4-pixel motion in 5 steps lands on pixel centres:
    // offsets −2…2, a fifth each, so per row 2/5 and 1/5 on either side, 6/5 in all.
    const float colour[4] = {0.5f, 0.25f, 0.125f, 1};
    Frame f = moving_square(0, colour, 4);
    double total_before[4] = {0, 0, 0, 0};
    for (int i = 0; i < kW * kH; ++i)
        for (int c = 0; c < 4; ++c)
            total_before[c] += f.rgba[static_cast<std::size_t>(i * 4 + c)];
    ASSERT_EQ(run("motion_blur", f, {}, {{"shutter", {1}}, {"steps", {5}}}), FB_STATUS_OK);
    double total_after[4] = {0, 0, 0, 0};
    for (int i = 0; i < kW * kH; ++i)
        for (int c = 0; c < 4; ++c)
            total_after[c] += f.rgba[static_cast<std::size_t>(i * 4 + c)];
    for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(total_after[c] - total_before[c], 4 * 1.2 * colour[c], 1e-5) << c;
    for (int y = 6; y < 10; ++y) {
        for (int x = 6; x < 10; ++x)
            EXPECT_NEAR(f.px(x, y)[0], colour[0], 1e-6) << x << "," << y;
        EXPECT_NEAR(f.px(5, y)[3], 0.4f, 1e-6);
        EXPECT_NEAR(f.px(4, y)[3], 0.2f, 1e-6);
        EXPECT_NEAR(f.px(10, y)[3], 0.4f, 1e-6);
        EXPECT_NEAR(f.px(11, y)[2], 0.2f * colour[2], 1e-6);
        EXPECT_EQ(f.px(3, y)[3], 0.0f);
    }
}

TEST(BuiltinShaders, MotionBlurGivesEveryTargetTheSameBlurAndChecksItsParameters) {
    // The shader sums in one fixed order: a user buffer the statement names gets the same
    // bytes as rgba, whichever target comes first.
    const float red[4] = {1, 0.5f, 0, 1};
    Frame a = moving_square(10, red, 5.3);
    for (int i = 0; i < kW * kH; ++i)
        a.m[static_cast<std::size_t>(i) * 3 + 1] += 0.05f * static_cast<float>(i % 3);
    Frame b = a;
    a.user = a.rgba;
    ASSERT_EQ(run("motion_blur", a, {FB_BUFFER_USER0 + 2, FB_BUFFER_RGBA}), FB_STATUS_OK);
    ASSERT_EQ(run("motion_blur", b, {}), FB_STATUS_OK);
    EXPECT_EQ(a.rgba, b.rgba);
    EXPECT_EQ(a.user, b.rgba);
    EXPECT_NE(b.rgba, moving_square(10, red, 5.3).rgba);
    Messages msgs;
    EXPECT_EQ(run("motion_blur", b, {}, {{"steps", {1}}}, {}, &msgs), FB_STATUS_ERROR);
    EXPECT_EQ(run("motion_blur", b, {}, {{"shutter", {1.5}}}, {}, &msgs), FB_STATUS_ERROR);
    EXPECT_EQ(msgs.errors.size(), 2u);
}

TEST(BuiltinShaders, LabelMatteTakesCoverageOfChosenLabels) {
    Frame f;
    f.tag[0] = 5, f.coverage[0] = 0.75f;
    f.tag[1] = 3, f.coverage[1] = 1.0f;
    f.tag[2] = 4000000001u, f.coverage[2] = 0.5f;
    ASSERT_EQ(run("label_matte", f, {FB_BUFFER_USER0 + 2}, {{"labels", {5, 4000000001.0}}}),
              FB_STATUS_OK);
    EXPECT_FLOAT_EQ(f.user[0 * 4], 0.75f);
    EXPECT_FLOAT_EQ(f.user[1 * 4], 0.0f);
    EXPECT_FLOAT_EQ(f.user[2 * 4 + 3], 0.5f);  // labels above 2^24 match exactly
    ASSERT_EQ(run("label_matte", f, {FB_BUFFER_USER0 + 2}, {{"labels", {5}}, {"invert", {1}}}),
              FB_STATUS_OK);
    EXPECT_FLOAT_EQ(f.user[0 * 4], 0.25f);
    EXPECT_FLOAT_EQ(f.user[1 * 4], 1.0f);
}

TEST(BuiltinShaders, ContourDrawsWhereLabelsOrNormalsChange) {
    Frame f;
    fill(f, 0.5f, 3);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            f.tag[y * kW + x] = x < 8 ? 1 : 2;
            f.n[(y * kW + x) * 3 + 2] = 1;
        }
    for (int x = 0; x < kW; ++x) {  // row 12 turns by 90 degrees
        f.n[(12 * kW + x) * 3 + 2] = 0;
        f.n[(12 * kW + x) * 3 + 1] = 1;
    }
    ASSERT_EQ(run("contour", f, {}, {{"color", {1, 0, 0, 1}}}), FB_STATUS_OK);
    EXPECT_FLOAT_EQ(f.px(7, 3)[0], 1.0f);  // label edge
    EXPECT_FLOAT_EQ(f.px(7, 3)[1], 0.0f);
    EXPECT_FLOAT_EQ(f.px(3, 11)[0], 1.0f);  // normal edge
    EXPECT_FLOAT_EQ(f.px(3, 3)[0], 0.5f);   // inside: untouched
}

TEST(BuiltinShaders, FilterIsAClampedSeparableBoxOrGauss) {
    Frame f;
    for (int i = 0; i < kW * kH * 4; ++i)
        f.rgba[static_cast<std::size_t>(i)] = static_cast<float>((i * 37) % 11);
    const std::vector<float> before = f.rgba;
    ASSERT_EQ(run("filter", f, {FB_BUFFER_RGBA}, {{"radius", {1}}}, {{"kind", "box"}}),
              FB_STATUS_OK);
    for (int y : {0, 7, 15})
        for (int x : {0, 5, 15}) {
            double s = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int xx = std::clamp(x + dx, 0, kW - 1),
                              yy = std::clamp(y + dy, 0, kH - 1);
                    s += before[static_cast<std::size_t>((yy * kW + xx) * 4 + 1)];
                }
            EXPECT_NEAR(f.rgba[static_cast<std::size_t>((y * kW + x) * 4 + 1)], s / 9, 1e-5)
                << x << "," << y;
        }
    Messages msgs;
    EXPECT_EQ(run("filter", f, {FB_BUFFER_TAG}, {}, {}, &msgs), FB_STATUS_ERROR);  // labels
    EXPECT_EQ(run("filter", f, {}, {}, {{"kind", "median"}}, &msgs), FB_STATUS_ERROR);
}

TEST(BuiltinShaders, ExposureGammaWorksOnUnpremultipliedColour) {
    Frame f;
    fill(f, 0.1f, 1);
    f.px(0, 0)[3] = 0.5f;  // colour 0.1 at alpha 0.5: unpremultiplied 0.2
    ASSERT_EQ(run("exposure_gamma", f, {}, {{"exposure", {1}}, {"gamma", {2}}}), FB_STATUS_OK);
    EXPECT_NEAR(f.px(0, 0)[0], std::sqrt(0.4) * 0.5, 1e-6);
    EXPECT_FLOAT_EQ(f.px(0, 0)[3], 0.5f);
    EXPECT_NEAR(f.px(1, 0)[0], std::sqrt(0.2), 1e-6);
}

TEST(ShaderRegistry, TableListsNamesBuffersAndParameters) {
    ShaderRegistry registry;
    const std::string table = registry.table();
    for (const char* name : {"depth_fade", "glow", "dof", "motion_blur", "motion_vectors",
                             "label_matte", "contour", "filter", "exposure_gamma"}) {
        EXPECT_NE(registry.find(name), nullptr) << name;
        EXPECT_NE(table.find(name), std::string::npos) << name;
    }
    EXPECT_NE(table.find("\"+rgba,-z\""), std::string::npos);
    EXPECT_NE(table.find("\"tfar\" scalar, default 100"), std::string::npos);
}

TEST(ShaderRegistry, RefusesATableOfAnotherAbiVersion) {
    ShaderRegistry registry;
    const FbShaderLibrary other = {FB_SHADER_ABI_VERSION + 1, "future", 0, nullptr};
    Diagnostics diags;
    EXPECT_FALSE(registry.add_library(&other, "libfuture.so", {"s.mi", 3, 1}, diags));
    EXPECT_TRUE(
        diags.contains("built for fbtrace shader ABI version 2, but this fbtrace has version 1"))
        << diags.format();
}

}  // namespace
}  // namespace fbtrace::output
