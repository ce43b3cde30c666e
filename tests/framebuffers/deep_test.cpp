// Deep samples (docs/compositing.md "Deep EXR"): one per surface, flattening to `+rgba`.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <vector>

#include "framebuffers/resolve.h"

namespace fbtrace::fb {
namespace {

struct Hit {
    float z;              // 0: a miss
    std::uint32_t id;     // the instance's id column (number + 1)
    std::uint32_t label;  // its tag
    float r, g, b;
};

// One 1 x 1 pixel holding `hits` (a box filter: equal weights), resolved with `+rgba` and deep.
struct DeepPixel {
    Plan plan;
    FrameBufferSet out;

    explicit DeepPixel(const std::vector<Hit>& hits) {
        plan.request(BufferId::kRgba, Interp::kInterpolate, Precision::kFloat);
        plan.request(BufferId::kDeep, Interp::kLast, Precision::kFloat);
        for (int i = 0; i < 12; ++i)
            plan.crypto[0].add("object " + std::to_string(i));
        SampleBlock block;
        block.configure(plan.channels(), plan);
        const std::size_t first = block.append(hits.size());
        for (std::size_t i = 0; i < hits.size(); ++i) {
            const Hit& h = hits[i];
            const std::size_t k = first + i;
            block.x(k) = block.y(k) = 0.5f;
            float* c = block.rgba(k);
            c[0] = h.r, c[1] = h.g, c[2] = h.b, c[3] = h.z > 0 ? 1.0f : 0.0f;
            block.z(k) = h.z;
            block.tag(k) = h.label;
            block.label(BufferId::kCryptoObject, k) = h.id;
        }
        PixelGrid grid;
        grid.reset({0, 0, 1, 1}, false);
        grid.begin[0] = static_cast<std::uint32_t>(first);
        grid.count[0] = static_cast<std::uint32_t>(hits.size());
        out = FrameBufferSet(plan, 1, 1);
        ResolveScratch scratch;
        Resolver(plan).resolve(grid, block, {0, 0, 1, 1}, 0, out, scratch);
    }
    const float* deep() const { return out.find(BufferId::kDeep, Interp::kLast)->values.data(); }
    const float* rgba() const {
        return out.find(BufferId::kRgba, Interp::kInterpolate)->values.data();
    }
    int count() const { return static_cast<int>(deep()[0]); }
    const float* record(int k) const { return deep() + 1 + k * kDeepRecord; }
    // OpenEXR's front-to-back flattening ("over").
    std::array<double, 4> flattened() const {
        std::array<double, 4> f{};
        for (int k = 0; k < count(); ++k) {
            const double keep = 1 - f[3];
            for (int c = 0; c < 4; ++c)
                f[static_cast<std::size_t>(c)] += keep * record(k)[c];
        }
        return f;
    }
};

void expect_flattens_to_rgba(const DeepPixel& p) {
    const std::array<double, 4> f = p.flattened();
    for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(f[static_cast<std::size_t>(c)], p.rgba()[c], 1e-6) << "component " << c;
}

TEST(Deep, OneSamplePerSurfaceFrontToBackWithoutTheMisses) {
    // Two samples of instance 1 at nearby depths, one of instance 2 behind, one miss.
    const DeepPixel p({{5.0f, 2, 9, 0, 0, 1},
                       {2.0f, 1, 7, 1, 0, 0},
                       {2.1f, 1, 7, 1, 0, 0},
                       {0.0f, 0, 0, 0, 0, 0}});
    ASSERT_EQ(p.count(), 2);
    EXPECT_EQ(p.record(0)[4], 2.0f);  // Z
    EXPECT_EQ(p.record(0)[5], 2.1f);  // ZBack
    EXPECT_EQ(p.record(0)[6], p.plan.crypto[0].ids[0]);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(p.record(0)[7]), 7u);
    EXPECT_EQ(p.record(0)[3], 0.5f);          // half the pixel
    EXPECT_EQ(p.record(1)[3], 0.25f / 0.5f);  // a quarter, behind a half
    EXPECT_EQ(std::bit_cast<std::uint32_t>(p.record(1)[7]), 9u);
    expect_flattens_to_rgba(p);
    const std::array<double, 4> f = p.flattened();
    EXPECT_NEAR(f[3], 0.75, 1e-7);  // the miss is the transparent quarter
}

TEST(Deep, ASurfaceFarBehindTheLastIsAnotherSampleAndInterleavedIdsSplit) {
    // Instance 1 at 2 and again at 3 (more than a tenth of the depth behind), instance 2 between.
    const DeepPixel p({{2.0f, 1, 1, 1, 1, 1},
                       {3.0f, 1, 1, 1, 1, 1},
                       {2.5f, 2, 2, 0, 1, 0},
                       {2.6f, 2, 2, 0, 1, 0}});
    ASSERT_EQ(p.count(), 3);
    EXPECT_EQ(p.record(0)[4], 2.0f);
    EXPECT_EQ(p.record(1)[4], 2.5f);
    EXPECT_EQ(p.record(1)[5], 2.6f);
    EXPECT_EQ(p.record(2)[4], 3.0f);
    expect_flattens_to_rgba(p);
    EXPECT_NEAR(p.flattened()[3], 1.0, 1e-7);
}

TEST(Deep, MoreSurfacesThanKeptMergeTheNearestInDepthAndStillFlatten) {
    // 11 instances at distinct depths: the two closest in depth merge until 8 are left.
    std::vector<Hit> hits;
    const float depths[11] = {1, 2, 3, 3.5f, 5, 6, 6.2f, 8, 9, 9.1f, 12};
    for (std::uint32_t i = 0; i < 11; ++i)
        hits.push_back({depths[i], i + 1, 100 + i, 0.1f * static_cast<float>(i), 0.5f, 0.25f});
    hits.push_back({0.0f, 0, 0, 0, 0, 0});
    const DeepPixel p(hits);
    ASSERT_EQ(p.count(), kDeepSurfaces);
    float last = 0;
    for (int k = 0; k < p.count(); ++k) {
        EXPECT_GE(p.record(k)[4], last);
        EXPECT_GE(p.record(k)[5], p.record(k)[4]);
        last = p.record(k)[5];
    }
    // 9 and 9.1 (0.1 apart), 6 and 6.2, then 3 and 3.5 merged.
    EXPECT_EQ(p.record(2)[4], 3.0f);
    EXPECT_EQ(p.record(2)[5], 3.5f);
    EXPECT_EQ(p.record(4)[4], 6.0f);
    EXPECT_EQ(p.record(4)[5], 6.2f);
    EXPECT_EQ(p.record(6)[4], 9.0f);
    EXPECT_EQ(p.record(6)[5], 9.1f);
    expect_flattens_to_rgba(p);
}

TEST(Deep, APixelThatSawNothingHasNoSample) {
    const DeepPixel p({{0.0f, 0, 0, 0, 0, 0}, {0.0f, 0, 0, 0, 0, 0}});
    EXPECT_EQ(p.count(), 0);
    EXPECT_EQ(p.rgba()[3], 0.0f);
}

}  // namespace
}  // namespace fbtrace::fb
