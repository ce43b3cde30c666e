// The buffer-kind table: its rows against the shader ABI, the plan and the sample block.
#include "framebuffers/buffer_kind.h"

#include <gtest/gtest.h>

#include "framebuffers/frame_buffer_set.h"
#include "framebuffers/plan.h"
#include "framebuffers/sample_block.h"
#include "output/fbtrace_shader.h"

namespace fbtrace::fb {
namespace {

struct Expected {
    BufferId id;
    const char* name;
    int abi;
    int components;
    bool labels;
};

// The main buffers as SPEC.md §1 and fbtrace_shader.h state them.
constexpr Expected kMain[] = {
    {BufferId::kRgba, "rgba", FB_BUFFER_RGBA, 4, false},
    {BufferId::kZ, "z", FB_BUFFER_Z, 1, false},
    {BufferId::kN, "n", FB_BUFFER_N, 3, false},
    {BufferId::kM, "m", FB_BUFFER_M, 3, false},
    {BufferId::kTag, "tag", FB_BUFFER_TAG, 1, true},
    {BufferId::kCoverage, "coverage", FB_BUFFER_COVERAGE, 1, false},
};

TEST(BufferKind, RowsAreInBufferIdOrderWithTheirNames) {
    ASSERT_EQ(kBufferKinds.size(), static_cast<std::size_t>(kBufferCount));
    for (int i = 0; i < kBufferCount; ++i) {
        const BufferId id = static_cast<BufferId>(i);
        EXPECT_EQ(buffer_kind(id).id, id);
        EXPECT_EQ(buffer_name(id), buffer_kind(id).name);
    }
    for (int n = 0; n < kUserBufferCount; ++n)
        EXPECT_EQ(buffer_name(user_buffer(n)), "fb" + std::to_string(n));
}

TEST(BufferKind, AbiIdsAreTheShaderHeadersValues) {
    for (const Expected& e : kMain)
        EXPECT_EQ(buffer_kind(e.id).abi_id, e.abi) << e.name;
    for (int n = 0; n < kUserBufferCount; ++n)
        EXPECT_EQ(buffer_kind(user_buffer(n)).abi_id, FB_BUFFER_USER0 + n) << n;
}

TEST(BufferKind, MainBuffersHaveFixedComponentsAndElements) {
    const UserBufferDecls user{};
    for (const Expected& e : kMain) {
        EXPECT_EQ(buffer_name(e.id), e.name);
        EXPECT_EQ(buffer_kind(e.id).components, e.components) << e.name;
        EXPECT_EQ(buffer_components(e.id, user), e.components) << e.name;
        EXPECT_EQ(buffer_is_integer(e.id, user), e.labels) << e.name;
    }
}

TEST(BufferKind, UserBuffersTakeTheDeclaredTypesComponents) {
    for (const DataTypeDesc& t : data_types()) {
        UserBufferDecls user{};
        user[3].declared = true;
        user[3].type = t.id;
        EXPECT_EQ(buffer_kind(user_buffer(3)).element, Element::kDeclared);
        EXPECT_EQ(buffer_components(user_buffer(3), user), t.components) << t.name;
        EXPECT_EQ(buffer_is_integer(user_buffer(3), user), t.id == DataTypeId::kTag) << t.name;
    }
}

TEST(BufferKind, CombineRulesPerModeAndElement) {
    struct Case {
        BufferId id;
        bool labels;
        CombineRule minus, plus;
    };
    const Case cases[] = {
        {BufferId::kRgba, false, CombineRule::kLastSample, CombineRule::kFilteredAverage},
        {BufferId::kZ, false, CombineRule::kLowestDepth, CombineRule::kAverageDepth},
        {BufferId::kN, false, CombineRule::kLastNormal, CombineRule::kAverageNormal},
        {BufferId::kM, false, CombineRule::kLastMotion, CombineRule::kAverageMotion},
        {BufferId::kTag, true, CombineRule::kMajorityLabel, CombineRule::kMaximumLabel},
        {BufferId::kCoverage, false, CombineRule::kMajorityCoverage,
         CombineRule::kMajorityCoverage},
        {BufferId::kFb0, false, CombineRule::kLastSample, CombineRule::kFilteredAverage},
        // Labels are never averaged.
        {BufferId::kFb0, true, CombineRule::kLastSample, CombineRule::kMaximumLabel},
    };
    for (const Case& c : cases) {
        EXPECT_EQ(combine_rule(c.id, Interp::kLast, c.labels), c.minus) << buffer_name(c.id);
        EXPECT_EQ(combine_rule(c.id, Interp::kInterpolate, c.labels), c.plus) << buffer_name(c.id);
    }
}

TEST(BufferKind, PaddingCopiesForMinusAndBridgesForPlus) {
    for (const BufferKind& k : kBufferKinds)
        EXPECT_EQ(pad_rule(k.id, Interp::kLast, false), PadRule::kNearest) << k.name;
    EXPECT_EQ(pad_rule(BufferId::kRgba, Interp::kInterpolate, false), PadRule::kBilinear);
    EXPECT_EQ(pad_rule(BufferId::kZ, Interp::kInterpolate, false), PadRule::kBilinearHits);
    EXPECT_EQ(pad_rule(BufferId::kN, Interp::kInterpolate, false), PadRule::kBilinearUnit);
    EXPECT_EQ(pad_rule(BufferId::kM, Interp::kInterpolate, false), PadRule::kBilinearNonNull);
    EXPECT_EQ(pad_rule(BufferId::kTag, Interp::kInterpolate, true), PadRule::kMaximum);
    EXPECT_EQ(pad_rule(BufferId::kCoverage, Interp::kInterpolate, false), PadRule::kNearest);
    EXPECT_EQ(pad_rule(BufferId::kFb5, Interp::kInterpolate, true), PadRule::kMaximum);
}

TEST(BufferKind, OnlyCoverageCryptomatteAndDeepKeepOnePlaneForBothModes) {
    for (const BufferKind& k : kBufferKinds)
        EXPECT_EQ(one_plane_for_both_modes(k.id),
                  k.id == BufferId::kCoverage || is_cryptomatte(k.id) || k.id == BufferId::kDeep)
            << k.name;
    Plan plan;
    plan.request(BufferId::kCoverage, Interp::kLast, Precision::kFloat);
    plan.request(BufferId::kCoverage, Interp::kInterpolate, Precision::kFloat);
    plan.request(BufferId::kZ, Interp::kLast, Precision::kFloat);
    plan.request(BufferId::kZ, Interp::kInterpolate, Precision::kFloat);
    const FrameBufferSet set(plan, 2, 2);
    EXPECT_EQ(set.planes().size(), 3u);
    EXPECT_EQ(set.find(BufferId::kCoverage, Interp::kInterpolate),
              set.find(BufferId::kCoverage, Interp::kLast));
}

TEST(BufferKind, DefaultModeIsInterpolateForColourOnly) {
    for (const Expected& e : kMain)
        EXPECT_EQ(buffer_kind(e.id).default_mode,
                  e.id == BufferId::kRgba ? Interp::kInterpolate : Interp::kLast)
            << e.name;
}

TEST(BufferKind, NoHitIsZeroAndEveryBufferIsShaderWritable) {
    for (const BufferKind& k : kBufferKinds) {
        EXPECT_EQ(k.no_hit, 0.0f) << k.name;
        EXPECT_TRUE(k.shader_writable) << k.name;  // fbtrace_shader.h: "may change every buffer"
    }
}

TEST(BufferKind, SampleBlockColumnsFollowTheTable) {
    Plan plan;
    plan.user[0] = {true, DataTypeId::kRgbFp, Interp::kInterpolate, UserContent::kMaterial};
    plan.user[1] = {true, DataTypeId::kTag, Interp::kLast, UserContent::kInstance};
    SampleChannels channels;
    channels.z = channels.n = channels.m = channels.tag = true;
    channels.user[0] = channels.user[1] = true;
    SampleBlock block;
    block.configure(channels, plan);
    for (const Expected& e : kMain) {
        const bool column = buffer_kind(e.id).sampled;
        EXPECT_EQ(column, e.id != BufferId::kCoverage) << e.name;
        EXPECT_EQ(block.components(e.id), column ? e.components : 0) << e.name;
        EXPECT_EQ(block.holds_labels(e.id), e.labels) << e.name;
    }
    EXPECT_EQ(block.user_components(0), 3);
    EXPECT_FALSE(block.user_integer(0));
    EXPECT_EQ(block.user_components(1), 1);
    EXPECT_TRUE(block.user_integer(1));
    EXPECT_EQ(block.user_components(2), 0);  // not asked for: no column
    // The named accessors the renderer uses are the generic columns.
    const std::size_t i = block.append(2) + 1;
    block.z(i) = 2.5f;
    block.tag(i) = 7;
    block.user_u(1, i) = 9;
    EXPECT_EQ(*block.values(BufferId::kZ, i), 2.5f);
    EXPECT_EQ(block.label(BufferId::kTag, i), 7u);
    EXPECT_EQ(block.label(user_buffer(1), i), 9u);
    EXPECT_EQ(block.rgba(i), block.values(BufferId::kRgba, i));
    EXPECT_EQ(block.user(0, i), block.values(user_buffer(0), i));
}

}  // namespace
}  // namespace fbtrace::fb
