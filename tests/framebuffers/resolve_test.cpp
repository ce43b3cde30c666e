// Table-driven tests of the sample-to-pixel rules of SPEC.md §1.
#include "framebuffers/resolve.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace fbtrace::fb {
namespace {

// One sample as a test writes it.
struct S {
    float rgba[4] = {0, 0, 0, 0};
    float z = 0;
    float n[3] = {0, 0, 0};
    float m[3] = {0, 0, 0};
    std::uint32_t tag = 0;
    float x = 0.5f, y = 0.5f;  // within the pixel
};

S hit(float z, std::uint32_t tag, float nz = 1) {
    S s;
    s.rgba[0] = s.rgba[1] = s.rgba[2] = 0.5f;
    s.rgba[3] = 1;
    s.z = z;
    s.n[2] = nz;
    s.tag = tag;
    return s;
}

S miss() {
    return S{};
}

// Resolves one 1×1 image whose only pixel holds `samples`, with every buffer planned.
struct OnePixel {
    Plan plan;
    FrameBufferSet out;

    OnePixel(const std::vector<S>& samples, bool coverage) {
        for (BufferId b :
             {BufferId::kRgba, BufferId::kZ, BufferId::kN, BufferId::kM, BufferId::kTag}) {
            plan.request(b, Interp::kLast, Precision::kFloat);
            plan.request(b, Interp::kInterpolate, Precision::kFloat);
        }
        if (coverage) plan.request(BufferId::kCoverage, Interp::kLast, Precision::kFloat);
        SampleBlock block;
        block.configure(plan.channels(), plan);
        const std::size_t first = block.append(samples.size());
        for (std::size_t i = 0; i < samples.size(); ++i) {
            const S& s = samples[i];
            const std::size_t k = first + i;
            block.x(k) = s.x;
            block.y(k) = s.y;
            std::copy(s.rgba, s.rgba + 4, block.rgba(k));
            block.z(k) = s.z;
            std::copy(s.n, s.n + 3, block.n(k));
            std::copy(s.m, s.m + 3, block.m(k));
            block.tag(k) = s.tag;
        }
        PixelGrid grid;
        grid.reset({0, 0, 1, 1}, false);
        grid.begin[0] = static_cast<std::uint32_t>(first);
        grid.count[0] = static_cast<std::uint32_t>(samples.size());
        out = FrameBufferSet(plan, 1, 1);
        Resolver resolver(plan);
        ResolveScratch scratch;
        resolver.resolve(grid, block, {0, 0, 1, 1}, 0, out, scratch);
    }
    const float* f(BufferId b, Interp m) const { return out.find(b, m)->values.data(); }
    std::uint32_t u(BufferId b, Interp m) const { return out.find(b, m)->labels[0]; }
};

constexpr Interp kMinus = Interp::kLast;
constexpr Interp kPlus = Interp::kInterpolate;

TEST(Resolve, RgbaLastAndAverage) {
    S a = hit(1, 1), b = hit(2, 2);
    b.rgba[0] = 1.0f;
    OnePixel p({a, b, miss()}, false);
    EXPECT_FLOAT_EQ(p.f(BufferId::kRgba, kMinus)[3], 0.0f);  // the last sample missed
    EXPECT_FLOAT_EQ(p.f(BufferId::kRgba, kPlus)[0], (0.5f + 1.0f) / 3.0f);
    EXPECT_FLOAT_EQ(p.f(BufferId::kRgba, kPlus)[3], 2.0f / 3.0f);
}

TEST(Resolve, HalfCoveredPixelKeepsHitDepth) {
    OnePixel p({hit(2, 1), miss(), hit(2, 1), miss()}, false);
    EXPECT_FLOAT_EQ(p.f(BufferId::kZ, kPlus)[0], 2.0f);   // not half of it
    EXPECT_FLOAT_EQ(p.f(BufferId::kZ, kMinus)[0], 2.0f);  // lowest hit depth
}

TEST(Resolve, DepthRules) {
    struct Case {
        std::vector<float> depths;
        float minus, plus;
    };
    const std::vector<Case> cases = {
        {{3, 1, 2}, 1, 2},
        {{0, 0}, 0, 0},  // no hit: infinite depth is 0
        {{0, 5}, 5, 5},
        {{1e30f, 1}, 1, 5e29f},  // huge depths average without overflow
    };
    for (const Case& c : cases) {
        std::vector<S> s;
        for (float z : c.depths)
            s.push_back(z > 0 ? hit(z, 1) : miss());
        OnePixel p(s, false);
        EXPECT_FLOAT_EQ(p.f(BufferId::kZ, kMinus)[0], c.minus);
        EXPECT_FLOAT_EQ(p.f(BufferId::kZ, kPlus)[0], c.plus);
    }
}

TEST(Resolve, OppositeNormalsFallBackToLastNonNull) {
    S a = hit(1, 1, 1), b = hit(1, 1, -1);
    OnePixel p({a, b, miss()}, false);
    const float* plus = p.f(BufferId::kN, kPlus);
    EXPECT_FLOAT_EQ(plus[2], -1.0f);  // cancelled: the last non-null normal
    EXPECT_FLOAT_EQ(p.f(BufferId::kN, kMinus)[2], -1.0f);
}

TEST(Resolve, NormalsAverageRenormalisedSkippingNull) {
    S a = hit(1, 1), b = hit(1, 1);
    a.n[0] = 1, a.n[2] = 0;
    b.n[1] = 1, b.n[2] = 0;
    OnePixel p({a, miss(), b}, false);
    const float* plus = p.f(BufferId::kN, kPlus);
    EXPECT_NEAR(plus[0], std::sqrt(0.5f), 1e-6);
    EXPECT_NEAR(plus[1], std::sqrt(0.5f), 1e-6);
    EXPECT_FLOAT_EQ(p.f(BufferId::kN, kMinus)[1], 1.0f);  // last non-null, the miss skipped
}

TEST(Resolve, MotionLastAndNonNullAverage) {
    S a = hit(1, 1), b = hit(1, 1);
    a.m[0] = 2;
    b.m[0] = 4;
    OnePixel p({a, b, miss()}, false);
    EXPECT_FLOAT_EQ(p.f(BufferId::kM, kPlus)[0], 3.0f);   // the null vector is excluded
    EXPECT_FLOAT_EQ(p.f(BufferId::kM, kMinus)[0], 0.0f);  // the last sample's vector
}

TEST(Resolve, LabelsStayIntegers) {
    const std::uint32_t big = (1u << 24) + 1, top = 0xffffffffu;
    OnePixel p({hit(1, top), hit(1, big)}, false);
    EXPECT_EQ(p.u(BufferId::kTag, kMinus), big);
    EXPECT_EQ(p.u(BufferId::kTag, kPlus), top);
}

TEST(Resolve, CoverageMajorityAndTies) {
    {  // 3 of 4 samples hit label 7
        OnePixel p({hit(1, 7), hit(1, 7), hit(2, 3), hit(1, 7)}, true);
        EXPECT_FLOAT_EQ(p.f(BufferId::kCoverage, kMinus)[0], 0.75f);
        EXPECT_EQ(p.u(BufferId::kTag, kMinus), 7u);
    }
    {  // a tie goes to the smaller mean depth
        OnePixel p({hit(5, 1), hit(2, 9), miss(), miss()}, true);
        EXPECT_FLOAT_EQ(p.f(BufferId::kCoverage, kMinus)[0], 0.25f);
        EXPECT_EQ(p.u(BufferId::kTag, kMinus), 9u);
    }
    {  // equal depths too: the smaller label
        OnePixel p({hit(2, 9), hit(2, 4)}, true);
        EXPECT_EQ(p.u(BufferId::kTag, kMinus), 4u);
    }
    {  // no labelled sample: coverage 0
        OnePixel p({miss(), hit(1, 0)}, true);
        EXPECT_FLOAT_EQ(p.f(BufferId::kCoverage, kMinus)[0], 0.0f);
    }
}

TEST(Resolve, CoverageCouplesMinusBuffersToTheMajorityObject) {
    S fore = hit(1, 5, 1);  // a minority object in front
    S back1 = hit(4, 8, -1), back2 = hit(3, 8, -1);
    back1.m[0] = 7;
    back2.m[0] = 6;
    OnePixel p({back1, fore, back2}, true);
    EXPECT_EQ(p.u(BufferId::kTag, kMinus), 8u);
    EXPECT_FLOAT_EQ(p.f(BufferId::kZ, kMinus)[0], 3.0f);   // lowest depth of label 8, not 1
    EXPECT_FLOAT_EQ(p.f(BufferId::kN, kMinus)[2], -1.0f);  // its last normal
    EXPECT_FLOAT_EQ(p.f(BufferId::kM, kMinus)[0], 6.0f);   // its last motion vector
    EXPECT_EQ(p.u(BufferId::kTag, kPlus), 8u);             // + stays the maximum label
    EXPECT_FLOAT_EQ(p.f(BufferId::kZ, kPlus)[0], 8.0f / 3.0f);
}

TEST(Resolve, NanColourPropagatesToFloatAverage) {
    S a = hit(1, 1);
    a.rgba[0] = std::numeric_limits<float>::quiet_NaN();
    OnePixel p({a, hit(1, 1)}, false);
    EXPECT_TRUE(std::isnan(p.f(BufferId::kRgba, kPlus)[0]));  // conversion maps it later
}

// A 5×1 image sampled at x = 0 and x = 4 only: `-` copies the nearest, `+` bridges.
TEST(Resolve, PaddingCopiesNearestAndBridges) {
    Plan plan;
    for (BufferId b : {BufferId::kRgba, BufferId::kZ, BufferId::kTag}) {
        plan.request(b, kMinus, Precision::kFloat);
        plan.request(b, kPlus, Precision::kFloat);
    }
    SampleBlock block;
    block.configure(plan.channels(), plan);
    const std::size_t first = block.append(2);
    const float depth[2] = {2, 0};  // the right sample missed
    const std::uint32_t tag[2] = {3, 0};
    for (int i = 0; i < 2; ++i) {
        const std::size_t k = first + static_cast<std::size_t>(i);
        block.x(k) = i == 0 ? 0.5f : 4.5f;
        block.y(k) = 0.5f;
        float* c = block.rgba(k);
        c[0] = c[1] = c[2] = static_cast<float>(i);
        c[3] = 1;
        block.z(k) = depth[i];
        block.tag(k) = tag[i];
    }
    PixelGrid grid;
    grid.reset({0, 0, 5, 1}, true);
    grid.begin[0] = static_cast<std::uint32_t>(first);
    grid.count[0] = 1;
    grid.begin[4] = static_cast<std::uint32_t>(first + 1);
    grid.count[4] = 1;
    for (int x = 1; x < 4; ++x)
        grid.cell[static_cast<std::size_t>(x)] = {0, 0, 4, 0};
    FrameBufferSet out(plan, 5, 1);
    Resolver resolver(plan);
    ResolveScratch scratch;
    resolver.resolve(grid, block, {0, 0, 5, 1}, 4, out, scratch);
    const Plane* rgba_minus = out.find(BufferId::kRgba, kMinus);
    const Plane* rgba_plus = out.find(BufferId::kRgba, kPlus);
    EXPECT_FLOAT_EQ(rgba_minus->values[4 * 1], 0.0f);  // nearest is x = 0
    EXPECT_FLOAT_EQ(rgba_minus->values[4 * 3], 1.0f);  // nearest is x = 4
    EXPECT_FLOAT_EQ(rgba_minus->values[4 * 2], 0.0f);  // tie: lower column
    EXPECT_FLOAT_EQ(rgba_plus->values[4 * 1], 0.25f);
    EXPECT_FLOAT_EQ(rgba_plus->values[4 * 3], 0.75f);
    const Plane* z_plus = out.find(BufferId::kZ, kPlus);
    EXPECT_FLOAT_EQ(z_plus->values[3], 2.0f);  // the no-hit corner is excluded
    EXPECT_EQ(out.find(BufferId::kTag, kPlus)->labels[2], 3u);
    EXPECT_EQ(out.find(BufferId::kTag, kMinus)->labels[3], 0u);
}

TEST(PixelFilter, BoxCountsBorderSamplesOnce) {
    PixelFilter box({FilterKind::kBox, 1, 1});
    EXPECT_EQ(box.halo(), 0);
    EXPECT_EQ(box.weight(-0.5f, 0), 1.0f);
    EXPECT_EQ(box.weight(0.5f, 0), 0.0f);
    PixelFilter gauss({FilterKind::kGauss, 3, 3});
    EXPECT_EQ(gauss.halo(), 1);
    EXPECT_GT(gauss.weight(0, 0), gauss.weight(1, 0));
    EXPECT_EQ(gauss.weight(1.5f, 0), 0.0f);
    PixelFilter mitchell({FilterKind::kMitchell, 4, 4});
    EXPECT_EQ(mitchell.halo(), 2);
    EXPECT_LT(mitchell.weight(1.5f, 0), 0.0f);  // negative lobe
}

}  // namespace
}  // namespace fbtrace::fb

namespace fbtrace::fb {
namespace {

// The rules of SPEC.md §1, one row per (buffer, mode) and exclusion, on one pixel.
struct Rule {
    const char* name;
    BufferId buffer;
    Interp mode;
    bool coverage;
    std::vector<S> samples;
    std::vector<float> expect;  // float planes
    std::uint32_t label = 0;    // integer planes
};

S with_n(S s, float x, float y, float z) {
    s.n[0] = x, s.n[1] = y, s.n[2] = z;
    return s;
}
S with_m(S s, float x, float y, float z) {
    s.m[0] = x, s.m[1] = y, s.m[2] = z;
    return s;
}
S with_rgba(S s, float r, float g, float b, float a) {
    s.rgba[0] = r, s.rgba[1] = g, s.rgba[2] = b, s.rgba[3] = a;
    return s;
}

const std::vector<Rule>& rules() {
    static const std::vector<Rule> table = {
        {"-rgba is the last sample",
         BufferId::kRgba,
         kMinus,
         false,
         {with_rgba(hit(1, 1), 1, 0, 0, 1), with_rgba(hit(1, 1), 0, 1, 0, 1)},
         {0, 1, 0, 1}},
        {"+rgba is the average (box 1)",
         BufferId::kRgba,
         kPlus,
         false,
         {with_rgba(hit(1, 1), 1, 0, 0, 1), miss()},
         {0.5f, 0, 0, 0.5f}},
        {"-z is the lowest hit depth",
         BufferId::kZ,
         kMinus,
         false,
         {hit(3, 1), miss(), hit(2, 1)},
         {2}},
        {"-z of no hits is 0", BufferId::kZ, kMinus, false, {miss(), miss()}, {0}},
        {"+z averages hits only", BufferId::kZ, kPlus, false, {hit(1, 1), miss(), hit(3, 1)}, {2}},
        {"-n is the last non-null normal",
         BufferId::kN,
         kMinus,
         false,
         {with_n(hit(1, 1), 1, 0, 0), miss()},
         {1, 0, 0}},
        {"+n skips null normals",
         BufferId::kN,
         kPlus,
         false,
         {with_n(hit(1, 1), 0, 1, 0), miss(), with_n(hit(1, 1), 0, 1, 0)},
         {0, 1, 0}},
        {"+n of opposite normals falls back",
         BufferId::kN,
         kPlus,
         false,
         {with_n(hit(1, 1), 0, 0, 1), with_n(hit(1, 1), 0, 0, -1)},
         {0, 0, -1}},
        {"-m is the last sample's vector, null or not",
         BufferId::kM,
         kMinus,
         false,
         {with_m(hit(1, 1), 1, 2, 3), hit(1, 1)},
         {0, 0, 0}},
        {"+m averages non-null vectors",
         BufferId::kM,
         kPlus,
         false,
         {with_m(hit(1, 1), 1, 0, 0), hit(1, 1), with_m(hit(1, 1), 3, 0, 0)},
         {2, 0, 0}},
        {"-tag is the last label", BufferId::kTag, kMinus, false, {hit(1, 9), hit(1, 4)}, {}, 4},
        {"-tag of a miss is 0", BufferId::kTag, kMinus, false, {hit(1, 9), miss()}, {}, 0},
        {"+tag is the maximum label",
         BufferId::kTag,
         kPlus,
         false,
         {hit(1, 9), hit(1, 4294967295u), hit(1, 4)},
         {},
         4294967295u},
        {"coverage of the majority label",
         BufferId::kCoverage,
         kMinus,
         true,
         {hit(1, 2), hit(1, 2), hit(1, 5), miss()},
         {0.5f}},
        {"coverage ignores label 0",
         BufferId::kCoverage,
         kMinus,
         true,
         {hit(1, 0), hit(1, 0), hit(1, 5), miss()},
         {0.25f}},
        {"coverage tie: smaller mean depth",
         BufferId::kTag,
         kMinus,
         true,
         {hit(4, 2), hit(1, 5)},
         {},
         5},
        {"coverage tie, equal depth: smaller label",
         BufferId::kTag,
         kMinus,
         true,
         {hit(1, 8), hit(1, 6)},
         {},
         6},
        {"coverage couples -z to the majority",
         BufferId::kZ,
         kMinus,
         true,
         {hit(1, 3), hit(5, 8), hit(6, 8)},
         {5}},
        {"coverage leaves +z alone",
         BufferId::kZ,
         kPlus,
         true,
         {hit(1, 3), hit(5, 8), hit(6, 8)},
         {4}},
        {"coverage couples -n",
         BufferId::kN,
         kMinus,
         true,
         {with_n(hit(2, 8), 0, 1, 0), with_n(hit(1, 3), 1, 0, 0), with_n(hit(2, 8), 0, 1, 0)},
         {0, 1, 0}},
        {"coverage couples -m",
         BufferId::kM,
         kMinus,
         true,
         {with_m(hit(2, 8), 4, 0, 0), with_m(hit(1, 8), 5, 0, 0), with_m(hit(1, 3), 9, 0, 0)},
         {5, 0, 0}},
    };
    return table;
}

TEST(ResolveRules, EveryRuleOfTheTable) {
    for (const Rule& rule : rules()) {
        OnePixel p(rule.samples, rule.coverage);
        const Plane* plane = p.out.find(rule.buffer, rule.mode);
        ASSERT_NE(plane, nullptr) << rule.name;
        if (plane->integer) {
            EXPECT_EQ(plane->labels[0], rule.label) << rule.name;
        } else {
            ASSERT_EQ(static_cast<std::size_t>(plane->components), rule.expect.size()) << rule.name;
            for (std::size_t c = 0; c < rule.expect.size(); ++c)
                EXPECT_FLOAT_EQ(plane->values[c], rule.expect[c]) << rule.name << " [" << c << "]";
        }
    }
}

// User buffers: a float buffer filters (+) or takes the last sample (-); a label buffer takes
// the maximum (+) or the last (-); `samples` counts.
TEST(ResolveRules, UserBuffers) {
    Plan plan;
    plan.user[0] = {true, DataTypeId::kRgbaFp, Interp::kInterpolate, UserContent::kAlbedo};
    plan.user[1] = {true, DataTypeId::kTag, Interp::kLast, UserContent::kInstance};
    plan.user[2] = {true, DataTypeId::kAFp, Interp::kInterpolate, UserContent::kSamples};
    plan.request(BufferId::kRgba, kPlus, Precision::k8);
    for (int b = 0; b < 3; ++b)
        for (Interp m : {kMinus, kPlus})
            plan.request(user_buffer(b), m, Precision::kFloat);
    SampleBlock block;
    block.configure(plan.channels(), plan);
    const std::size_t first = block.append(3);
    const float values[3] = {1, 2, 6};
    const std::uint32_t ids[3] = {7, 4000000000u, 5};
    for (std::size_t i = 0; i < 3; ++i) {
        const std::size_t k = first + i;
        block.x(k) = block.y(k) = 0.5f;
        std::fill_n(block.rgba(k), 4, 0.0f);
        std::fill_n(block.user(0, k), 4, values[i]);
        block.user_u(1, k) = ids[i];
        block.user(2, k)[0] = 0.0f;
    }
    PixelGrid grid;
    grid.reset({0, 0, 1, 1}, false);
    grid.begin[0] = static_cast<std::uint32_t>(first);
    grid.count[0] = 3;
    FrameBufferSet out(plan, 1, 1);
    ResolveScratch scratch;
    Resolver(plan).resolve(grid, block, {0, 0, 1, 1}, 0, out, scratch);
    EXPECT_FLOAT_EQ(out.find(user_buffer(0), kPlus)->values[0], 3.0f);
    EXPECT_FLOAT_EQ(out.find(user_buffer(0), kMinus)->values[0], 6.0f);
    EXPECT_EQ(out.find(user_buffer(1), kPlus)->labels[0], 4000000000u);
    EXPECT_EQ(out.find(user_buffer(1), kMinus)->labels[0], 5u);
    EXPECT_FLOAT_EQ(out.find(user_buffer(2), kPlus)->values[0], 3.0f);
}

// A pixel whose filter weights sum to less than zero (lanczos's negative lobes outweigh its
// own samples) falls back to the plain average of its own samples.
TEST(ResolveRules, ZeroOrNegativeFilterWeightSumFallsBack) {
    Plan plan;
    plan.filter = {FilterKind::kLanczos, 4, 4};
    plan.request(BufferId::kRgba, kPlus, Precision::kFloat);
    SampleBlock block;
    block.configure(plan.channels(), plan);
    PixelGrid grid;
    grid.reset({0, 0, 5, 5}, false);
    // The centre pixel (2, 2): one sample near its corner, value 1. Its four 1.5-away
    // neighbours (in the middle of pixels (0|4, 2) and (2, 0|4) ... at dx = ±1.5) hold value 9
    // with weight sinc(1.5)·sinc(0.75) < 0 each.
    auto add = [&](int px, int py, float x, float y, float v, int n) {
        const std::size_t first = block.append(static_cast<std::size_t>(n));
        const std::size_t gi = grid.index(px, py);
        grid.begin[gi] = static_cast<std::uint32_t>(first);
        grid.count[gi] = static_cast<std::uint32_t>(n);
        for (int i = 0; i < n; ++i) {
            const std::size_t k = first + static_cast<std::size_t>(i);
            block.x(k) = x;
            block.y(k) = y;
            std::fill_n(block.rgba(k), 4, v);
        }
    };
    add(2, 2, 2.99f, 2.99f, 1.0f, 1);
    add(1, 2, 1.0f, 2.5f, 9.0f, 8);
    add(3, 2, 4.0f, 2.5f, 9.0f, 8);
    add(2, 1, 2.5f, 1.0f, 9.0f, 8);
    add(2, 3, 2.5f, 4.0f, 9.0f, 8);
    FrameBufferSet out(plan, 5, 5);
    ResolveScratch scratch;
    Resolver(plan).resolve(grid, block, {2, 2, 3, 3}, 0, out, scratch);
    const Plane* p = out.find(BufferId::kRgba, kPlus);
    EXPECT_FLOAT_EQ(p->values[p->index(5, 2, 2)], 1.0f);
}

TEST(ResolveRules, InfiniteColourStaysInfiniteInFloat) {
    S a = hit(1, 1);
    a.rgba[1] = INFINITY;
    OnePixel p({a, hit(1, 1)}, false);
    EXPECT_TRUE(std::isinf(p.f(BufferId::kRgba, kPlus)[1]));
}

}  // namespace
}  // namespace fbtrace::fb
