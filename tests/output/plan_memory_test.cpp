// A plan allocates storage only for the buffers its output statements name.
#include <gtest/gtest.h>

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
