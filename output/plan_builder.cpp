// Plan building: which frame buffers the validated output statements need (SPEC.md §1).
#include "output/plan_builder.h"

#include "output/shader_call.h"

#include <algorithm>
#include <array>

namespace fbtrace::output {
namespace {

// What needs the renderer to light: the types that read lit colour of the rgba buffer ...
// (alpha, and s, its synonym, come from coverage alone).
constexpr std::array<fb::Semantic, 5> kLitSemantics = {
    fb::Semantic::kColorAlpha, fb::Semantic::kColor, fb::Semantic::kRgbe,
    fb::Semantic::kUvIntensity, fb::Semantic::kDeep};
// ... and the user-buffer contents that are lighting terms (SCENE.md "fbN content").
constexpr std::array<fb::UserContent, 3> kLitContents = {
    fb::UserContent::kDiffuse, fb::UserContent::kSpecular, fb::UserContent::kShadow};

template <typename Array, typename Value>
bool contains(const Array& a, Value v) {
    return std::find(a.begin(), a.end(), v) != a.end();
}

bool needs_lighting(const TypeItem& item, const fb::UserBufferDecls& user) {
    if (fb::is_user_buffer(item.buffer))
        return contains(kLitContents,
                        user[static_cast<std::size_t>(fb::user_index(item.buffer))].content);
    return (item.buffer == fb::BufferId::kRgba || item.buffer == fb::BufferId::kDeep) &&
           contains(kLitSemantics, fb::data_type(item.type).semantic);
}

}  // namespace

fb::Plan build_plan(const std::vector<ResolvedStatement>& statements,
                    const fb::UserBufferDecls& user, fb::FilterDesc filter) {
    fb::Plan plan;
    plan.user = user;
    plan.filter = filter;
    plan.lighting = false;
    for (const ResolvedStatement& s : statements) {
        // Output shaders may read and change any buffer, colour included.
        if (s.statement.kind == StatementKind::kShader) plan.lighting = true;
        for (const TypeItem& item : s.items) {
            if (fb::is_cryptomatte(item.buffer))
                plan.request_ranks(item.buffer, s.statement.ranks.value_or(fb::kDefaultRanks),
                                   s.statement.rank_data);
            else
                plan.request(item.buffer, item.mode, fb::data_type(item.requested).precision);
            if (needs_lighting(item, user)) plan.lighting = true;
        }
        // A shader's own buffers (its declared type list) exist for it too.
        if (s.call)
            for (const TypeItem& item : s.call->needs) {
                if (fb::is_cryptomatte(item.buffer))
                    plan.request_ranks(item.buffer, fb::kDefaultRanks);
                else
                    plan.request(item.buffer, item.mode, fb::data_type(item.type).precision);
            }
    }
    // RGBA always exists (seed); `+` is its default.
    if (!plan.planned(fb::BufferId::kRgba))
        plan.request(fb::BufferId::kRgba, fb::Interp::kInterpolate, fb::Precision::k8);
    return plan;
}

}  // namespace fbtrace::output
