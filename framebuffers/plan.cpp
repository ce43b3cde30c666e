// Plan: which frame buffers a render computes, in which +/- modes and at which precision.
#include "framebuffers/plan.h"

#include <algorithm>

namespace fbtrace::fb {
namespace {

struct ContentName {
    UserContent content;
    std::string_view name;
};
constexpr std::array<ContentName, 12> kContents = {{
    {UserContent::kMaterial, "material"},
    {UserContent::kAlbedo, "albedo"},
    {UserContent::kDiffuse, "diffuse"},
    {UserContent::kSpecular, "specular"},
    {UserContent::kShadow, "shadow"},
    {UserContent::kP, "P"},
    {UserContent::kUv, "uv"},
    {UserContent::kNg, "Ng"},
    {UserContent::kInstance, "instance"},
    {UserContent::kPrimitive, "primitive"},
    {UserContent::kTime, "time"},
    {UserContent::kSamples, "samples"},
}};

struct FilterName {
    FilterKind kind;
    std::string_view name;
    float width;  // default full width (SPEC.md §4)
};
constexpr std::array<FilterName, 5> kFilters = {{
    {FilterKind::kBox, "box", 1.0f},
    {FilterKind::kTriangle, "triangle", 2.0f},
    {FilterKind::kGauss, "gauss", 3.0f},
    {FilterKind::kMitchell, "mitchell", 4.0f},
    {FilterKind::kLanczos, "lanczos", 4.0f},
}};

constexpr std::array<std::string_view, kBufferCount> kBufferNames = {
    "rgba", "z",   "n",   "m",   "tag", "coverage", "fb0",
    "fb1",  "fb2", "fb3", "fb4", "fb5", "fb6",      "fb7"};

}  // namespace

std::optional<UserContent> find_user_content(std::string_view name) {
    for (const ContentName& c : kContents)
        if (c.name == name) return c.content;
    return std::nullopt;
}

std::string_view name_of(UserContent c) {
    return kContents[static_cast<int>(c)].name;
}

std::optional<FilterKind> find_filter(std::string_view name) {
    for (const FilterName& f : kFilters)
        if (f.name == name) return f.kind;
    return std::nullopt;
}

std::string_view name_of(FilterKind k) {
    return kFilters[static_cast<int>(k)].name;
}

float default_filter_width(FilterKind k) {
    return kFilters[static_cast<int>(k)].width;
}

std::string_view buffer_name(BufferId b) {
    return kBufferNames[index_of(b)];
}

int buffer_components(BufferId b, const UserBufferDecls& user) {
    switch (b) {
        case BufferId::kRgba:
            return 4;
        case BufferId::kZ:
        case BufferId::kTag:
        case BufferId::kCoverage:
            return 1;
        case BufferId::kN:
        case BufferId::kM:
            return 3;
        default:
            break;
    }
    const UserBufferDecl& d = user[user_index(b)];
    // A user buffer keeps every component its declared type has (rgbe, vta: their sources).
    switch (data_type(d.type).semantic) {
        case Semantic::kColorAlpha:
        case Semantic::kRgbe:
            return 4;
        case Semantic::kColor:
        case Semantic::kNormal:
        case Semantic::kMotion:
            return 3;
        case Semantic::kUvAlpha:
        case Semantic::kUvIntensity:
            return 2;
        default:
            return 1;
    }
}

bool buffer_is_integer(BufferId b, const UserBufferDecls& user) {
    if (b == BufferId::kTag) return true;
    if (!is_user_buffer(b)) return false;
    return data_type(user[user_index(b)].type).semantic == Semantic::kLabel;
}

void Plan::request(BufferId b, Interp mode, Precision p) {
    BufferPlan& bp = (*this)[b];
    bp.modes[static_cast<int>(mode)] = true;
    bp.precision = std::max(bp.precision, p);
    bp.components = buffer_components(b, user);
    bp.integer = buffer_is_integer(b, user);
}

SampleChannels Plan::channels() const {
    SampleChannels ch;
    ch.color = lighting;
    const bool coverage = planned(BufferId::kCoverage);
    // Coverage needs labels, and depths for its tie rule (SPEC.md §1).
    ch.z = planned(BufferId::kZ) || coverage;
    ch.n = planned(BufferId::kN);
    ch.m = planned(BufferId::kM);
    ch.tag = planned(BufferId::kTag) || coverage;
    for (int i = 0; i < kUserBufferCount; ++i)
        ch.user[i] = planned(user_buffer(i));
    return ch;
}

}  // namespace fbtrace::fb
