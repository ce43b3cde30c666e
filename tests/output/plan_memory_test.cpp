// A plan allocates storage only for the buffers its output statements name, and that storage
// starts at zero without a zero-fill pass (framebuffers/zeroed_storage.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>

#include "framebuffers/frame_buffer_set.h"
#include "framebuffers/sample_block.h"
#include "output/plan_builder.h"
#include "output/validate.h"

namespace fbtrace::output {
namespace {

fb::Plan plan_for(const std::vector<std::pair<const char*, const char*>>& outputs) {
    std::vector<OutputStatement> statements(outputs.size());
    for (std::size_t i = 0; i < outputs.size(); ++i) {
        statements[i].type_text = outputs[i].first;
        statements[i].format = outputs[i].second;
        statements[i].file = "out";
    }
    Diagnostics diags;
    std::vector<ResolvedStatement> resolved;
    EXPECT_TRUE(validate_statements(statements, {}, 64, 64, diags, resolved)) << diags.format();
    return build_plan(resolved, {}, {});
}

TEST(PlanMemory, RgbaOnlyAllocatesNothingElse) {
    const fb::Plan plan = plan_for({{"+rgba", "ct"}});
    for (int b = 0; b < fb::kBufferCount; ++b)
        EXPECT_EQ(plan.buffers[b].planned(), b == fb::index_of(fb::BufferId::kRgba)) << b;
    const fb::FrameBufferSet set(plan, 640, 480);
    ASSERT_EQ(set.planes().size(), 1u);
    EXPECT_EQ(set.bytes(), 640u * 480u * 4u * sizeof(float));
    fb::SampleBlock block;
    block.configure(plan.channels(), plan);
    block.append(5000);
    // Columns: x, y and rgba only — no z, n, m, tag or user storage.
    EXPECT_EQ(block.capacity_bytes(), block.capacity() * 6 * sizeof(float));
}

TEST(PlanMemory, PlanesStartAtZeroAndCopyTheirValues) {
    // Large enough for calloc to take fresh pages, and small ones from the heap, twice each so
    // the second allocation reuses memory the first one freed after writing it.
    for (int round = 0; round < 2; ++round)
        for (int side : {3, 1500}) {
            fb::FrameBufferSet set(plan_for({{"z", "zt"}, {"tag", "tt"}}), side, side);
            for (fb::Plane& p : set.planes()) {
                if (p.integer) {
                    EXPECT_TRUE(std::all_of(p.labels.begin(), p.labels.end(), [](auto v) { return v == 0; }));
                    std::fill(p.labels.begin(), p.labels.end(), 0xdeadbeefu);
                } else {
                    EXPECT_TRUE(std::all_of(p.values.begin(), p.values.end(), [](float v) {
                        return std::bit_cast<std::uint32_t>(v) == 0;
                    }));
                    std::fill(p.values.begin(), p.values.end(), -1.5f);
                }
            }
            const fb::FrameBufferSet copy = set;
            for (const fb::Plane& p : copy.planes())
                EXPECT_TRUE(p.integer ? std::all_of(p.labels.begin(), p.labels.end(),
                                                    [](auto v) { return v == 0xdeadbeefu; })
                                      : std::all_of(p.values.begin(), p.values.end(),
                                                    [](float v) { return v == -1.5f; }));
        }
    // A value-constructed plane stores its value.
    fb::ZeroedStorage<float> filled(5, 2.0f);
    EXPECT_TRUE(std::all_of(filled.begin(), filled.end(), [](float v) { return v == 2.0f; }));
}

TEST(PlanMemory, EachBufferAddsOnlyItsOwnStorage) {
    const fb::Plan plan = plan_for({{"+rgba", "ct"}, {"-z", "zt"}, {"tag", "tt"}});
    const fb::FrameBufferSet set(plan, 10, 10);
    EXPECT_EQ(set.planes().size(), 3u);
    EXPECT_EQ(set.bytes(), 100u * (4 + 1) * sizeof(float) + 100u * sizeof(std::uint32_t));
    fb::SampleBlock block;
    block.configure(plan.channels(), plan);
    EXPECT_EQ(block.capacity_bytes(), block.capacity() * (6 + 1 + 1) * 4);
}

TEST(PlanMemory, AlphaOnlyOutputsNeedNoLighting) {
    EXPECT_FALSE(plan_for({{"a", "st"}, {"z", "zt"}}).lighting);
    EXPECT_TRUE(plan_for({{"rgba", "ct"}}).lighting);
}

}  // namespace
}  // namespace fbtrace::output
