// Plan: which frame buffers a render computes, in which +/- modes and at which precision.
#include "framebuffers/plan.h"

#include <algorithm>

namespace fbtrace::fb {
namespace {

struct ContentName {
    UserContent content;
    std::string_view name;
    std::string_view meaning;
};
constexpr std::array<ContentName, kUserContentCount> kContents = {{
    {UserContent::kMaterial, "material", "the material's fbN constant"},
    {UserContent::kAlbedo, "albedo", "the material's diffuse colour, alpha 1; no hit: 0"},
    {UserContent::kDiffuse, "diffuse", "direct diffuse lighting; no hit: 0"},
    {UserContent::kSpecular, "specular", "direct specular lighting; no hit: 0"},
    {UserContent::kShadow, "shadow", "fraction of the light reaching the point (1 = unshadowed)"},
    {UserContent::kP, "P", "hit position, world space, scene units"},
    {UserContent::kUv, "uv", "interpolated texture coordinates u, v"},
    {UserContent::kNg, "Ng", "geometric normal facing the ray, world space"},
    {UserContent::kInstance, "instance", "placed instance number + 1; no hit: 0"},
    {UserContent::kPrimitive, "primitive", "triangle number + 1; no hit: 0"},
    {UserContent::kTime, "time", "the sample's time in the motion interval 0..1"},
    {UserContent::kSamples, "samples", "samples taken in the pixel"},
    {UserContent::kRasterMotion, "raster_motion",
     "raster motion of the hit point over the shutter interval (one frame), pixels, x right, y "
     "up (Nuke): forward.u forward.v = position at the interval's end - at its start; "
     "backward.u backward.v = -forward (constant velocity); no hit or static: 0"},
    {UserContent::kBlenderVector, "blender_vector",
     "raster motion of the hit point over the shutter interval (one frame), pixels, x right, y "
     "up, as Blender's Vector pass: X Y = previous - current, Z W = current - next, both "
     "-(position at the interval's end - at its start); no hit or static: 0"},
}};

constexpr bool contents_in_order() {
    for (std::size_t i = 0; i < kContents.size(); ++i)
        if (static_cast<std::size_t>(kContents[i].content) != i || kContents[i].name.empty())
            return false;
    return true;
}
static_assert(contents_in_order(), "kContents must list every UserContent, in order");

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

}  // namespace

std::optional<UserContent> find_user_content(std::string_view name) {
    for (const ContentName& c : kContents)
        if (c.name == name) return c.content;
    return std::nullopt;
}

std::string_view name_of(UserContent c) {
    return kContents[static_cast<int>(c)].name;
}

std::string_view content_meaning(UserContent c) {
    return kContents[static_cast<int>(c)].meaning;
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
    return buffer_kind(b).name;
}

int buffer_components(BufferId b, const UserBufferDecls& user) {
    const BufferKind& kind = buffer_kind(b);
    if (kind.components > 0) return kind.components;
    if (kind.element == Element::kRanks) return 2 * kDefaultRanks;
    if (kind.element == Element::kDeepRecords) return kDeepComponents;
    // A user buffer keeps every component its declared type has (rgbe, vta: their sources).
    return data_type(user[user_index(b)].type).components;
}

bool buffer_is_integer(BufferId b, const UserBufferDecls& user) {
    switch (buffer_kind(b).element) {
        case Element::kFloat:
        case Element::kRanks:
        case Element::kDeepRecords:
            return false;
        case Element::kLabel:
            return true;
        case Element::kDeclared:
            break;
    }
    return data_type(user[user_index(b)].type).semantic == Semantic::kLabel;
}

void Plan::request(BufferId b, Interp mode, Precision p) {
    BufferPlan& wanted = (*this)[b];
    wanted.modes[static_cast<int>(mode)] = true;
    wanted.precision = std::max(wanted.precision, p);
    // Cryptomatte layers keep the ranks asked for (request_ranks), else the default.
    if (buffer_kind(b).element != Element::kRanks || wanted.components == 0)
        wanted.components = buffer_components(b, user);
    wanted.integer = buffer_is_integer(b, user);
}

void Plan::request_ranks(BufferId b, int ranks, bool data) {
    request(b, Interp::kLast, Precision::kFloat);
    // The largest ranks any statement asks for, with data if any asks: the plane holds the
    // pairs, then kRankData values per rank.
    const auto layer = static_cast<std::size_t>(crypto_layer(b));
    crypto_ranks[layer] = std::max(crypto_ranks[layer], std::clamp(ranks, 1, kMaxRanks));
    crypto_data[layer] = crypto_data[layer] || data;
    (*this)[b].components = crypto_ranks[layer] * (2 + (crypto_data[layer] ? kRankData : 0));
}

bool SampleChannels::wants(BufferId b) const {
    switch (b) {
        case BufferId::kRgba:
            return true;
        case BufferId::kZ:
            return z;
        case BufferId::kN:
            return n;
        case BufferId::kM:
            return m;
        case BufferId::kTag:
            return tag;
        case BufferId::kCoverage:
        case BufferId::kCryptoLabel:  // reads the tag column
        case BufferId::kDeep:         // reads rgba, z, tag and the instance ids
            return false;
        case BufferId::kCryptoObject:
            return instance;
        case BufferId::kCryptoMaterial:
            return material;
        default:
            return user[user_index(b)];
    }
}

SampleChannels Plan::channels() const {
    SampleChannels ch;
    ch.color = lighting;
    const bool coverage = planned(BufferId::kCoverage);
    // Coverage needs labels, and depths for its tie rule (SPEC.md §1).
    ch.z = planned(BufferId::kZ) || coverage;
    ch.n = planned(BufferId::kN);
    ch.m = planned(BufferId::kM);
    const bool deep = planned(BufferId::kDeep);
    const bool rank_data = crypto_data[0] || crypto_data[1] || crypto_data[2];
    ch.z = ch.z || deep || rank_data;
    ch.n = ch.n || rank_data;
    ch.m = ch.m || rank_data;
    ch.tag = planned(BufferId::kTag) || coverage || planned(BufferId::kCryptoLabel) || deep;
    ch.instance = planned(BufferId::kCryptoObject) || deep;
    ch.material = planned(BufferId::kCryptoMaterial);
    for (int i = 0; i < kUserBufferCount; ++i)
        ch.user[i] = planned(user_buffer(i));
    return ch;
}

}  // namespace fbtrace::fb
