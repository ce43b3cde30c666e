// Tests of the conversions from planes to data types and back (SPEC.md §2).
#include "framebuffers/convert.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "framebuffers/half.h"
#include "tests/support/test_support.h"

namespace fbtrace::fb {
namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
using T = DataTypeId;

Plane float_plane(BufferId b, int components, const std::vector<float>& values) {
    Plane p;
    p.buffer = b;
    p.components = components;
    p.values.assign(values.begin(), values.end());
    return p;
}

Plane rgba_plane(std::vector<float> values) {
    return float_plane(BufferId::kRgba, 4, values);
}

/// Converts a width × height plane, failing the test on an error.
TypedImage must_convert(const Plane& p, int w, int h, DataTypeId t, const ConvertOptions& o = {}) {
    std::string error;
    std::optional<TypedImage> im = convert(p, w, h, t, o, error);
    EXPECT_TRUE(im.has_value()) << error;
    return im ? *im : TypedImage{};
}

/// All components of pixel (x, y) as unsigned integers.
std::vector<std::uint32_t> pixel(const TypedImage& im, int x = 0, int y = 0) {
    std::vector<std::uint32_t> v;
    for (int c = 0; c < im.components(); ++c)
        v.push_back(im.uint_at(x, y, c));
    return v;
}

using U = std::vector<std::uint32_t>;

struct QuantizeCase {
    float v;
    std::uint32_t max;
    std::uint32_t expected;
};

TEST(Quantize, RoundsHalfStepsUpAndClamps) {
    const QuantizeCase cases[] = {
        {0.5f / 255.0f, 255, 1},
        {1.5f / 255.0f, 255, 2},
        {254.5f / 255.0f, 255, 255},
        {127.5f / 255.0f, 255, 128},
        {0.5f / 65535.0f, 65535, 1},
        {65534.5f / 65535.0f, 65535, 65535},
        {32767.5f / 65535.0f, 65535, 32768},
        {0.49f / 255.0f, 255, 0},
        {0.0f, 255, 0},
        {1.0f, 255, 255},
        {1.0f, 65535, 65535},
        {-0.25f, 255, 0},
        {7.0f, 255, 255},
        {-kInf, 65535, 0},
        {kInf, 65535, 65535},
        {kNan, 255, 0},
    };
    for (const QuantizeCase& c : cases)
        EXPECT_EQ(quantize(c.v, c.max), c.expected) << c.v << " to " << c.max;
}

TEST(Quantize, EveryExactLevelMapsToItself) {
    for (std::uint32_t m : {255u, 65535u})
        for (std::uint32_t k = 0; k <= m; ++k)
            ASSERT_EQ(quantize(static_cast<float>(k) / static_cast<float>(m), m), k) << m;
}

TEST(Sanitize, MapsNanAndInfinities) {
    EXPECT_EQ(sanitize(kNan), 0.0f);
    EXPECT_EQ(sanitize(kInf), std::numeric_limits<float>::max());
    EXPECT_EQ(sanitize(-kInf), 0.0f);
    EXPECT_EQ(sanitize(0.25f), 0.25f);
    EXPECT_EQ(sanitize(-2.0f), -2.0f);
}

// NaN -> 0, +Inf -> max, -Inf -> 0 for every integer type (1 × 1 images: du = dv = 0).
TEST(Convert, NanAndInfinityToEveryIntegerType) {
    struct Expect {
        float in;
        std::uint32_t scalar;  // colour, alpha: 0 or 1 (the maximum)
        U rgbe;
        std::uint32_t bit;
    };
    const Expect expects[] = {
        {kNan, 0, {0, 0, 0, 0}, 0},
        {kInf, 1, {255, 255, 255, 255}, 1},
        {-kInf, 0, {0, 0, 0, 0}, 0},
    };
    int checked = 0;
    for (const DataTypeDesc& d : data_types()) {
        if (d.component != ComponentType::kU8 && d.component != ComponentType::kU16 &&
            d.component != ComponentType::kBit)
            continue;
        for (const Expect& e : expects) {
            const Plane p = rgba_plane({e.in, e.in, e.in, e.in});
            const TypedImage im = must_convert(p, 1, 1, d.id);
            const std::uint32_t max = d.component == ComponentType::kU8 ? 255u : 65535u;
            U want(static_cast<std::size_t>(d.components), e.scalar * max);
            if (d.semantic == Semantic::kRgbe) want = e.rgbe;
            if (d.semantic == Semantic::kBit) want = {e.bit};
            if (d.semantic == Semantic::kUvAlpha || d.semantic == Semantic::kUvIntensity)
                want = {32768, 32768};
            EXPECT_EQ(pixel(im), want) << d.name << " from " << e.in;
        }
        ++checked;
    }
    EXPECT_EQ(checked, 12);  // rgba rgba_16 rgb rgb_16 rgbe a a_16 s s_16 vta vts bit
}

// The seed's table: s, s_16, s_fp are "synonymous with" a, a_16, a_fp. Every plane a can be
// converted from gives the same image (of type a) under every option; the others fail alike.
TEST(Convert, SynonymsGiveTheImagesOfTheTypesTheyStandFor) {
    const std::vector<std::pair<T, T>> synonyms = {
        {T::kS, T::kA}, {T::kS16, T::kA16}, {T::kSFp, T::kAFp}};
    std::vector<float> v;
    for (int i = 0; i < 4 * 6; ++i)
        v.push_back(static_cast<float>((i * 37) % 23) / 11.0f - 0.3f);  // above 1, negative too
    v[5] = kNan;
    const std::vector<Plane> planes = {rgba_plane(v), float_plane(BufferId::kFb2, 1, v)};
    std::vector<ConvertOptions> options(5);
    options[1].gamma = 2.2f;
    options[2].dither = true;
    options[3].premultiply = false;
    options[4].colorclip = ColorClip::kAlpha;
    int compared = 0;
    for (const auto& [s, a] : synonyms) {
        EXPECT_EQ(canonical_type(s), a);
        EXPECT_EQ(data_type(s).semantic, Semantic::kAlpha);
        for (const Plane& p : planes)
            for (const ConvertOptions& o : options) {
                const int w = p.components == 4 ? 3 : 12;
                const TypedImage from_s = must_convert(p, w, 2, s, o);
                EXPECT_EQ(from_s.type, a) << data_type(s).name;
                EXPECT_EQ(from_s.bytes, must_convert(p, w, 2, a, o).bytes) << data_type(s).name;
                ++compared;
            }
        std::string error;
        EXPECT_FALSE(convert(float_plane(BufferId::kN, 3, {1, 2, 3}), 1, 1, s, {}, error));
    }
    EXPECT_EQ(compared, 30);
    for (const DataTypeDesc& d : data_types()) {
        if (d.id != T::kS && d.id != T::kS16 && d.id != T::kSFp) {
            EXPECT_EQ(canonical_type(d.id), d.id);
        }
    }
    EXPECT_EQ(find_data_type("s"), T::kS);  // the keyword stays
}

TEST(Convert, FloatTypesKeepNanAndInfinity) {
    const Plane p = rgba_plane({kNan, kInf, -kInf, 0.5f});
    const TypedImage fp = must_convert(p, 1, 1, T::kRgbaFp);
    EXPECT_TRUE(std::isnan(fp.float_at(0, 0, 0)));
    EXPECT_EQ(fp.float_at(0, 0, 1), kInf);
    EXPECT_EQ(fp.float_at(0, 0, 2), -kInf);
    const TypedImage h = must_convert(p, 1, 1, T::kRgbaH);
    EXPECT_TRUE(std::isnan(h.float_at(0, 0, 0)));
    EXPECT_EQ(h.uint_at(0, 0, 1), 0x7c00u);
    EXPECT_EQ(h.uint_at(0, 0, 2), 0xfc00u);
}

struct ClipCase {
    const char* name;
    ColorClip clip;
    bool desaturate;
    std::vector<float> in;  // premultiplied RGBA
    U out;                  // rgba, 8-bit
};

TEST(Convert, ColorclipAndDesaturate) {
    const ClipCase cases[] = {
        // rgb: RGB to 0..1, then alpha to max(R,G,B)..1.
        {"rgb clips", ColorClip::kRgb, false, {1.5f, 0.5f, -0.2f, 0.3f}, {255, 128, 0, 255}},
        {"rgb raises alpha", ColorClip::kRgb, false, {0.2f, 0.4f, 0.6f, 0.5f}, {51, 102, 153, 153}},
        {"rgb alpha above 1",
         ColorClip::kRgb,
         false,
         {0.2f, 0.4f, 0.6f, 1.5f},
         {51, 102, 153, 255}},
        // alpha: alpha to 0..1, then RGB to 0..A.
        {"alpha", ColorClip::kAlpha, false, {0.8f, 0.2f, 0.0f, 0.5f}, {128, 51, 0, 128}},
        {"alpha above 1", ColorClip::kAlpha, false, {0.4f, 1.2f, 0.0f, 1.5f}, {102, 255, 0, 255}},
        {"alpha zero", ColorClip::kAlpha, false, {0.4f, 0.2f, 0.6f, 0.0f}, {0, 0, 0, 0}},
        // raw: each channel on its own.
        {"raw", ColorClip::kRaw, false, {1.5f, 0.5f, 0.2f, 0.3f}, {255, 128, 51, 77}},
        {"raw negative", ColorClip::kRaw, false, {-1.0f, 2.0f, 0.5f, -0.5f}, {0, 255, 128, 0}},
        // desaturate: the colour scaled as a whole, hue kept.
        {"desaturate rgb", ColorClip::kRgb, true, {2.0f, 1.0f, 0.5f, 1.0f}, {255, 128, 64, 255}},
        {"desaturate in range",
         ColorClip::kRgb,
         true,
         {0.5f, 0.25f, 0.0f, 1.0f},
         {128, 64, 0, 255}},
        {"desaturate alpha", ColorClip::kAlpha, true, {0.8f, 0.4f, 0.2f, 0.5f}, {128, 64, 32, 128}},
        {"desaturate raw", ColorClip::kRaw, true, {3.0f, 1.5f, 0.0f, 0.5f}, {255, 128, 0, 128}},
    };
    for (const ClipCase& c : cases) {
        ConvertOptions o;
        o.colorclip = c.clip;
        o.desaturate = c.desaturate;
        EXPECT_EQ(pixel(must_convert(rgba_plane(c.in), 1, 1, T::kRgba, o)), c.out) << c.name;
    }
}

TEST(Convert, HalfStepsRoundUpThroughConvert) {
    const float h8 = 0.5f / 255.0f, h16 = 0.5f / 65535.0f;
    ConvertOptions raw;
    raw.colorclip = ColorClip::kRaw;
    EXPECT_EQ(pixel(must_convert(rgba_plane({h8, 1.5f / 255.0f, 0.0f, h8}), 1, 1, T::kRgba, raw)),
              (U{1, 2, 0, 1}));
    EXPECT_EQ(pixel(must_convert(rgba_plane({h16, 0.0f, 1.0f, h16}), 1, 1, T::kRgba16, raw)),
              (U{1, 0, 65535, 1}));
    EXPECT_EQ(pixel(must_convert(float_plane(BufferId::kFb0, 1, {h16}), 1, 1, T::kA16)), (U{1}));
}

TEST(Convert, ClipsOnlyIntegerTypes) {
    const Plane p = rgba_plane({2.0f, -1.0f, 0.5f, 3.0f});
    const TypedImage fp = must_convert(p, 1, 1, T::kRgbaFp);
    EXPECT_EQ(fp.float_at(0, 0, 0), 2.0f);
    EXPECT_EQ(fp.float_at(0, 0, 1), -1.0f);
    EXPECT_EQ(fp.float_at(0, 0, 3), 3.0f);
    EXPECT_EQ(must_convert(p, 1, 1, T::kRgbaH).float_at(0, 0, 0), 2.0f);
    EXPECT_EQ(pixel(must_convert(p, 1, 1, T::kRgba16)), (U{65535, 0, 32768, 65535}));
}

TEST(Convert, PremultiplyOff) {
    ConvertOptions o;
    o.premultiply = false;
    // Premultiplied (0.25, 0.5, 0.125) at alpha 0.5 is the colour (0.5, 1, 0.25).
    EXPECT_EQ(pixel(must_convert(rgba_plane({0.25f, 0.5f, 0.125f, 0.5f}), 1, 1, T::kRgba, o)),
              (U{128, 255, 64, 128}));
    const TypedImage fp = must_convert(rgba_plane({0.25f, 0.5f, 0.125f, 0.5f}), 1, 1, T::kRgbFp, o);
    EXPECT_EQ(fp.float_at(0, 0, 0), 0.5f);
    EXPECT_EQ(fp.float_at(0, 0, 1), 1.0f);
    EXPECT_EQ(fp.float_at(0, 0, 2), 0.25f);
    // Alpha 0: the colour is left as it is, never divided by zero.
    o.colorclip = ColorClip::kRaw;
    EXPECT_EQ(pixel(must_convert(rgba_plane({0.2f, 0.4f, 0.6f, 0.0f}), 1, 1, T::kRgba, o)),
              (U{51, 102, 153, 0}));
    const TypedImage zero = must_convert(rgba_plane({0.2f, 0.4f, 0.6f, 0.0f}), 1, 1, T::kRgbaFp, o);
    EXPECT_EQ(zero.float_at(0, 0, 0), 0.2f);
    EXPECT_EQ(zero.float_at(0, 0, 3), 0.0f);
    o.colorclip = ColorClip::kRgb;
    EXPECT_EQ(pixel(must_convert(rgba_plane({0, 0, 0, 0}), 1, 1, T::kRgba, o)), (U{0, 0, 0, 0}));
    // On: premultiplied values are written as they are.
    EXPECT_EQ(pixel(must_convert(rgba_plane({0.25f, 0.5f, 0.125f, 0.5f}), 1, 1, T::kRgba)),
              (U{64, 128, 32, 128}));
}

TEST(Convert, GammaOnColourOfIntegerTypesOnly) {
    ConvertOptions o;
    o.gamma = 2.2f;
    const Plane p = rgba_plane({0.5f, 0.25f, 0.0f, 0.5f});
    const std::uint32_t g05 = quantize(std::pow(0.5f, 1.0f / 2.2f), 255);    // 186
    const std::uint32_t g025 = quantize(std::pow(0.25f, 1.0f / 2.2f), 255);  // 136
    EXPECT_EQ(g05, 186u);
    EXPECT_EQ(pixel(must_convert(p, 1, 1, T::kRgba, o)), (U{g05, g025, 0, 128}));
    EXPECT_EQ(pixel(must_convert(p, 1, 1, T::kRgb16, o))[0],
              quantize(std::pow(0.5f, 1.0f / 2.2f), 65535));
    EXPECT_EQ(pixel(must_convert(p, 1, 1, T::kA, o)), (U{128}));  // alpha: no gamma
    EXPECT_EQ(must_convert(p, 1, 1, T::kRgbaFp, o).float_at(0, 0, 0), 0.5f);
    EXPECT_EQ(must_convert(p, 1, 1, T::kRgbaH, o).float_at(0, 0, 0), 0.5f);
    EXPECT_EQ(pixel(must_convert(p, 1, 1, T::kS, o)), (U{128}));  // s is alpha: no gamma
    std::string error;
    o.gamma = 0.0f;
    EXPECT_FALSE(convert(p, 1, 1, T::kRgba, o, error));
    EXPECT_NE(error.find("gamma"), std::string::npos);
}

TEST(Dither, OffsetsArePositionalAndSymmetric) {
    std::set<float> tile;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            const float d = dither_offset(x, y);
            EXPECT_GT(d, -0.5f);
            EXPECT_LT(d, 0.5f);
            EXPECT_EQ(d, dither_offset(x + 16, y + 48));
            tile.insert(d);
        }
    EXPECT_EQ(tile.size(), 256u);  // every threshold once per tile
}

double channel_mean(const TypedImage& im, int c) {
    double sum = 0;
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x)
            sum += im.uint_at(x, y, c);
    return sum / (static_cast<double>(im.width) * im.height);
}

TEST(Dither, DeterministicAndMeanPreserving) {
    const int w = 64, h = 48;
    ConvertOptions o;
    o.dither = true;
    o.colorclip = ColorClip::kRaw;
    for (float level : {0.5f, 0.3f, 0.25f, 0.9f}) {
        const Plane p = rgba_plane(std::vector<float>(w * h * 4, level));
        for (DataTypeId t : {T::kRgba, T::kRgba16}) {
            const TypedImage a = must_convert(p, w, h, t, o);
            const TypedImage b = must_convert(p, w, h, t, o);
            EXPECT_EQ(a.bytes, b.bytes);  // deterministic
            const double max = t == T::kRgba ? 255.0 : 65535.0;
            for (int c = 0; c < 4; ++c)
                EXPECT_NEAR(channel_mean(a, c) / max, level, 1e-3) << level << " channel " << c;
        }
    }
    // Without dither a flat 0.5 rounds to 128: the mean test above is not vacuous.
    const Plane half = rgba_plane(std::vector<float>(w * h * 4, 0.5f));
    ConvertOptions plain;
    plain.colorclip = ColorClip::kRaw;
    EXPECT_GT(std::abs(channel_mean(must_convert(half, w, h, T::kRgba, plain), 0) / 255.0 - 0.5),
              1e-3);
}

TEST(Dither, NeverOnFloatOrHalfTypes) {
    const int w = 16, h = 16;
    std::vector<float> values;
    for (int i = 0; i < w * h * 4; ++i)
        values.push_back(static_cast<float>(i % 97) / 96.0f);
    const Plane p = rgba_plane(values);
    ConvertOptions on;
    on.dither = true;
    for (DataTypeId t : {T::kRgbaFp, T::kRgbFp, T::kRgbaH, T::kRgbH, T::kAFp, T::kSFp, T::kRgbe})
        EXPECT_EQ(must_convert(p, w, h, t, on).bytes, must_convert(p, w, h, t).bytes)
            << data_type(t).name;
    EXPECT_NE(must_convert(p, w, h, T::kRgba, on).bytes, must_convert(p, w, h, T::kRgba).bytes);
}

TEST(Rgbe, EncodeTable) {
    struct Case {
        float rgb[3];
        std::uint8_t e[4];
    };
    const Case cases[] = {
        {{0, 0, 0}, {0, 0, 0, 0}},
        {{1e-38f, 1e-38f, 0}, {0, 0, 0, 0}},  // below 1e-32: black
        {{1e-33f, 0, 0}, {0, 0, 0, 0}},
        {{1.0f, 0.5f, 0.25f}, {128, 64, 32, 129}},  // frexp(1) = 0.5 · 2^1
        {{65504.0f, 0, 0}, {255, 0, 0, 144}},       // 0.99951 · 2^16
        {{1e30f, 0, 0}, {201, 0, 0, 228}},          // 0.78886 · 2^100
        {{-1.0f, 0.5f, 0.25f}, {0, 128, 64, 128}},  // negative clamps to 0
        {{-5.0f, -1.0f, -0.0f}, {0, 0, 0, 0}},
        {{kNan, 0.5f, 0}, {0, 128, 0, 128}},
        {{kInf, 0, 0}, {255, 0, 0, 255}},               // beyond the largest exponent: saturate
        {{3e38f, 3e38f, 1e38f}, {255, 255, 150, 255}},  // 1e38 · 2^-119
    };
    for (const Case& c : cases) {
        std::uint8_t e[4];
        rgbe_encode(c.rgb, e);
        EXPECT_EQ(U(e, e + 4), U(c.e, c.e + 4)) << c.rgb[0] << " " << c.rgb[1] << " " << c.rgb[2];
    }
}

TEST(Rgbe, DecodeAndRoundTrip) {
    float rgb[3];
    const std::uint8_t black[4] = {200, 100, 50, 0};
    rgbe_decode(black, rgb);
    EXPECT_EQ(rgb[0], 0.0f);  // E = 0 is black whatever the mantissas
    const std::uint8_t one[4] = {128, 64, 0, 129};
    rgbe_decode(one, rgb);
    EXPECT_FLOAT_EQ(rgb[0], 128.5f / 128.0f);
    EXPECT_FLOAT_EQ(rgb[1], 64.5f / 128.0f);
    EXPECT_FLOAT_EQ(rgb[2], 0.5f / 128.0f);
    for (float v : {1e30f, 65504.0f, 1.0f, 1e-30f, 1.0e38f}) {
        const float in[3] = {v, v * 0.5f, v * 0.125f};
        std::uint8_t e[4];
        rgbe_encode(in, e);
        rgbe_decode(e, rgb);
        for (int i = 0; i < 3; ++i)
            EXPECT_NEAR(rgb[i], in[i], v / 256.0f) << v;
    }
}

TEST(Convert, RgbeThroughConvert) {
    ConvertOptions o;
    o.gamma = 2.2f;  // not applied: rgbe is an HDR type
    o.dither = true;
    const TypedImage im =
        must_convert(rgba_plane({65504.0f, 0, 0, 1, kNan, 0, 0, 1}), 2, 1, T::kRgbe, o);
    EXPECT_EQ(pixel(im, 0), (U{255, 0, 0, 144}));
    EXPECT_EQ(pixel(im, 1), (U{0, 0, 0, 0}));
}

TEST(Convert, HalfRoundsToNearestEven) {
    struct Case {
        float v;
        std::uint32_t bits;
    };
    const Case cases[] = {
        {65504.0f, 0x7bff},                  // the largest half
        {65519.0f, 0x7bff},                  // below the midpoint to 65536
        {65520.0f, 0x7c00},                  // the midpoint rounds (to even) to Inf
        {std::ldexp(1.0f, -24), 0x0001},     // smallest subnormal
        {std::ldexp(1.0f, -25), 0x0000},     // half of it: ties to even (0)
        {std::ldexp(3.0f, -25), 0x0002},     // 1.5 subnormal steps: ties to even (2)
        {std::ldexp(1.0f, -14), 0x0400},     // smallest normal
        {std::ldexp(1023.0f, -24), 0x03ff},  // largest subnormal
        {1.0f, 0x3c00},
        {-2.0f, 0xc000},
        {1.0f + std::ldexp(1.0f, -11), 0x3c00},  // tie between 1 and 1 + 2^-10: even
    };
    std::vector<float> values;
    for (const Case& c : cases)
        values.insert(values.end(), {c.v, c.v, c.v, c.v});
    const int n = static_cast<int>(std::size(cases));
    const TypedImage im = must_convert(rgba_plane(values), n, 1, T::kRgbaH);
    for (int i = 0; i < n; ++i)
        EXPECT_EQ(im.uint_at(i, 0, 0), cases[i].bits) << cases[i].v;
}

TEST(Convert, LabelsStayIntegers) {
    Plane p;
    p.buffer = BufferId::kTag;
    p.components = 1;
    p.integer = true;
    p.labels = {(1u << 24) + 1u, 4294967295u, 0u, 16777217u};
    const TypedImage im = must_convert(p, 2, 2, T::kTag);
    EXPECT_EQ(im.uint_at(0, 0, 0), 16777217u);
    EXPECT_EQ(im.uint_at(1, 0, 0), 4294967295u);
    EXPECT_EQ(im.uint_at(0, 1, 0), 0u);
    std::string error;
    const std::optional<Plane> back = to_plane(im, error);
    ASSERT_TRUE(back) << error;
    EXPECT_TRUE(back->integer);
    EXPECT_EQ(back->labels, p.labels);
    // A label plane converts to nothing but tag, and tag needs a label plane.
    EXPECT_FALSE(convert(p, 2, 2, T::kZ, {}, error));
    EXPECT_NE(error.find("integer plane of buffer tag"), std::string::npos) << error;
    EXPECT_FALSE(convert(float_plane(BufferId::kZ, 1, {1, 2, 3, 4}), 2, 2, T::kTag, {}, error));
    EXPECT_NE(error.find("type \"tag\""), std::string::npos) << error;
}

TEST(Convert, AlphaSynonymsAndBitFromRgba) {
    // Two pixels: a red half-covered one and an empty one.
    const Plane p = rgba_plane({0.5f, 0.0f, 0.0f, 0.5f, 0.0f, 0.0f, 0.0f, 0.0f});
    EXPECT_EQ(pixel(must_convert(p, 2, 1, T::kA)), (U{128}));
    EXPECT_EQ(must_convert(p, 2, 1, T::kAFp).float_at(0, 0, 0), 0.5f);
    // s, s_16, s_fp: alpha (the seed's synonyms), not a luma (0.2126 · 0.5 here).
    EXPECT_EQ(pixel(must_convert(p, 2, 1, T::kS16)), (U{quantize(0.5f, 65535)}));
    EXPECT_EQ(must_convert(p, 2, 1, T::kSFp).float_at(0, 0, 0), 0.5f);
    const TypedImage bit = must_convert(p, 2, 1, T::kBit);
    EXPECT_EQ(bit.uint_at(0, 0, 0), 1u);
    EXPECT_EQ(bit.uint_at(1, 0, 0), 0u);
    EXPECT_EQ(pixel(must_convert(p, 2, 1, T::kRgb), 0), (U{128, 0, 0}));
}

TEST(Convert, BumpBasisVectors) {
    // 3 × 2 alpha field (row 0 bottom): du to the right, dv upward, 0 at the border.
    //   row 1: 0.5 0.5 1.0
    //   row 0: 0.0 0.5 0.5
    std::vector<float> v;
    for (float a : {0.0f, 0.5f, 0.5f, 0.5f, 0.5f, 1.0f})
        v.insert(v.end(), {a, a, a, a});
    const TypedImage vta = must_convert(rgba_plane(v), 3, 2, T::kVta);
    const auto enc = [](float d) { return quantize(0.5f + 0.5f * d, 65535); };
    EXPECT_EQ(pixel(vta, 0, 0), (U{enc(0.5f), enc(0.5f)}));
    EXPECT_EQ(pixel(vta, 1, 0), (U{enc(0.0f), enc(0.0f)}));
    EXPECT_EQ(pixel(vta, 2, 0), (U{enc(0.0f), enc(0.5f)}));  // last column: du = 0
    EXPECT_EQ(pixel(vta, 1, 1), (U{enc(0.5f), enc(0.0f)}));  // top row: dv = 0
    EXPECT_EQ(pixel(vta, 2, 1), (U{32768, 32768}));
    // vts differentiates intensity: the same field in colour with alpha 1 gives the same.
    std::vector<float> c;
    for (float a : {0.0f, 0.5f, 0.5f, 0.5f, 0.5f, 1.0f})
        c.insert(c.end(), {a, a, a, 1.0f});
    const TypedImage vts = must_convert(rgba_plane(c), 3, 2, T::kVts);
    EXPECT_EQ(pixel(vts, 0, 0), (U{enc(luma(0.5f, 0.5f, 0.5f)), enc(luma(0.5f, 0.5f, 0.5f))}));
    // Steep slopes clamp: d = +1 gives 65535, d = -1 gives 0.
    const TypedImage steep =
        must_convert(float_plane(BufferId::kFb1, 1, {0.0f, 1.0f}), 2, 1, T::kVta);
    EXPECT_EQ(pixel(steep, 0, 0), (U{65535, 32768}));
    const TypedImage down =
        must_convert(float_plane(BufferId::kFb1, 1, {3.0f, -2.0f}), 2, 1, T::kVta);
    EXPECT_EQ(pixel(down, 0, 0), (U{0, 32768}));
}

TEST(Convert, VectorAndScalarBuffersAsTheyAre) {
    const Plane z = float_plane(BufferId::kZ, 1, {2.0f, 0.0f, 1e6f});
    const TypedImage zi = must_convert(z, 3, 1, T::kZ);
    EXPECT_EQ(zi.float_at(0, 0, 0), 2.0f);
    EXPECT_EQ(zi.float_at(1, 0, 0), 0.0f);  // no hit stays 0
    EXPECT_EQ(zi.float_at(2, 0, 0), 1e6f);
    const Plane n = float_plane(BufferId::kN, 3, {0.0f, -1.0f, 0.0f, 0.6f, 0.0f, 0.8f});
    EXPECT_EQ(must_convert(n, 2, 1, T::kN).float_at(0, 0, 1), -1.0f);
    EXPECT_EQ(must_convert(n, 2, 1, T::kM).float_at(1, 0, 2), 0.8f);
    const Plane cov = float_plane(BufferId::kCoverage, 1, {0.25f});
    EXPECT_EQ(must_convert(cov, 1, 1, T::kCoverage).float_at(0, 0, 0), 0.25f);
    std::string error;
    EXPECT_FALSE(convert(n, 2, 1, T::kZ, {}, error));
    EXPECT_EQ(error, "type \"z\" cannot be converted from a 3-component plane of buffer n");
}

TEST(Convert, UserBuffersByComponentCount) {
    const Plane fb4 = float_plane(BufferId::kFb3, 4, {0.25f, 0.5f, 0.75f, 1.0f});
    EXPECT_EQ(pixel(must_convert(fb4, 1, 1, T::kRgba)), (U{64, 128, 191, 255}));
    const Plane fb1 = float_plane(BufferId::kFb0, 1, {0.5f});
    EXPECT_EQ(pixel(must_convert(fb1, 1, 1, T::kRgba)), (U{128, 128, 128, 255}));
    EXPECT_EQ(pixel(must_convert(fb1, 1, 1, T::kA)), (U{128}));
    EXPECT_EQ(pixel(must_convert(fb1, 1, 1, T::kS)), (U{128}));
    EXPECT_EQ(must_convert(fb1, 1, 1, T::kZ).float_at(0, 0, 0), 0.5f);
    const Plane fb3 = float_plane(BufferId::kFb2, 3, {1.0f, 2.0f, 3.0f});
    EXPECT_EQ(must_convert(fb3, 1, 1, T::kN).float_at(0, 0, 2), 3.0f);
    EXPECT_EQ(pixel(must_convert(fb3, 1, 1, T::kRgb16)), (U{65535, 65535, 65535}));
    std::string error;
    EXPECT_FALSE(convert(float_plane(BufferId::kFb5, 2, {0, 0}), 1, 1, T::kN, {}, error));
    EXPECT_EQ(error, "type \"n\" cannot be converted from a 2-component plane of buffer fb5");
}

TEST(Convert, RejectsPlanesOfTheWrongSize) {
    std::string error;
    EXPECT_FALSE(convert(rgba_plane({0, 0, 0, 0}), 2, 1, T::kRgba, {}, error));
    EXPECT_EQ(error, "a 4-component plane of buffer rgba holds 4 values, not 2 x 1 x 4");
    EXPECT_FALSE(convert(rgba_plane({}), -1, 1, T::kRgba, {}, error));
    EXPECT_TRUE(convert(rgba_plane({}), 0, 0, T::kRgba, {}, error));
}

// Every type back and forth: to_plane() then convert() gives the same image (colorclip raw, so
// that colour data which is not premultiplied is not clipped to its alpha).
TEST(ToPlane, InvertsConvertForEveryType) {
    ConvertOptions raw;
    raw.colorclip = ColorClip::kRaw;
    for (const DataTypeDesc& d : data_types()) {
        const TypedImage im = test::sample_image(d.id, 7, 5, 3);
        std::string error;
        const std::optional<Plane> p = to_plane(im, error);
        ASSERT_TRUE(p) << d.name << ": " << error;
        EXPECT_EQ(p->buffer, d.buffer) << d.name;
        const TypedImage back = must_convert(*p, 7, 5, d.id, raw);
        EXPECT_EQ(back.bytes, im.bytes) << d.name;
    }
}

TEST(ToPlane, ValuesAndShapes) {
    TypedImage rgb;
    rgb.allocate(T::kRgb16, 1, 1);
    rgb.set_uint(0, 0, 0, 65535);
    rgb.set_uint(0, 0, 1, 32768);
    std::string error;
    std::optional<Plane> p = to_plane(rgb, error);
    ASSERT_TRUE(p);
    EXPECT_EQ(p->components, 4);
    EXPECT_EQ(std::vector<float>(p->values.begin(), p->values.end()),
              (std::vector<float>{1.0f, 32768.0f / 65535.0f, 0.0f, 1.0f}));
    EXPECT_EQ(p->mode, Interp::kInterpolate);
    TypedImage e;
    e.allocate(T::kRgbe, 1, 1);
    for (int c = 0; c < 4; ++c)
        e.set_uint(0, 0, c, std::vector<std::uint32_t>{128, 64, 0, 129}[c]);
    p = to_plane(e, error);
    ASSERT_TRUE(p);
    EXPECT_FLOAT_EQ(p->values[0], 128.5f / 128.0f);
    EXPECT_EQ(p->values[3], 1.0f);
    TypedImage z;
    z.allocate(T::kZ, 2, 1);
    z.bytes.pop_back();
    EXPECT_FALSE(to_plane(z, error));
    EXPECT_NE(error.find("7 bytes"), std::string::npos) << error;
}

// A plane of awkward values (NaN, infinities, negatives, values above 1) of `components`
// floats, or labels, per pixel.
Plane awkward_plane(int components, bool labels, int w, int h) {
    Plane p;
    p.components = components;
    p.integer = labels;
    const std::size_t n = static_cast<std::size_t>(w) * h * components;
    const float specials[] = {kNan, kInf, -kInf, -0.5f, 1.5f, 0.0f, 1.0f, 3.0f};
    std::uint32_t state = 1;
    for (std::size_t i = 0; i < n; ++i) {
        state = state * 1103515245u + 12345u;
        if (labels) {
            p.labels.push_back(state >> 28);
            continue;
        }
        const float v = static_cast<float>(state >> 8 & 0xffff) / 50000.0f - 0.1f;
        p.values.push_back(state >> 24 == 7 ? specials[state >> 4 & 7] : v);
    }
    return p;
}

// Row blocks in parallel: every type from every plane it accepts, with every option, gives the
// same bytes on one thread and on several, and into reused storage (larger, not zeroed) as
// into fresh storage.
TEST(Convert, RowBlocksGiveTheSameBytesForAnyThreadCountAndReusedStorage) {
    const int w = 301, h = 157;  // several row blocks, the last one short
    tbb::task_arena one(1), four(4);
    for (const auto& [components, labels] :
         {std::pair{1, false}, {2, false}, {3, false}, {4, false}, {1, true}}) {
        const Plane p = awkward_plane(components, labels, w, h);
        for (const DataTypeDesc& d : data_types())
            for (const ConvertOptions o :
                 {ConvertOptions{}, ConvertOptions{ColorClip::kAlpha, false, 2.2f, true, true},
                  ConvertOptions{ColorClip::kRaw, true, 1.0f, true, false}}) {
                std::string error;
                TypedImage serial, parallel, reused;
                const bool ok =
                    one.execute([&] { return convert_into(p, w, h, d.id, o, serial, error); });
                if (!ok) continue;
                reused.bytes.assign(serial.bytes.size() + 99, 0xab);
                ASSERT_TRUE(four.execute([&] {
                    return convert_into(p, w, h, d.id, o, parallel, error);
                })) << error;
                ASSERT_TRUE(convert_into(p, w, h, d.id, o, reused, error)) << error;
                EXPECT_EQ(serial.bytes, parallel.bytes) << d.name << " from " << components;
                EXPECT_EQ(serial.bytes, reused.bytes) << d.name << " from " << components;
                EXPECT_EQ(reused.width, w);
                EXPECT_EQ(reused.type, canonical_type(d.id));
            }
    }
}

}  // namespace
}  // namespace fbtrace::fb
