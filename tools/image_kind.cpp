// How the companion tools present each kind of data.
#include "tools/image_kind.h"

#include <array>

namespace fbtrace::tools {
namespace {

using fb::Semantic;
using V = Visual;

// In Semantic order. The value plane is fb::to_plane's: colour always has four channels
// there (alpha 1 for rgb and rgbe, rgbe decoded), of which `values` names the meaningful ones.
constexpr std::array<KindDesc, 14> kKinds = {{
    {Semantic::kColorAlpha, "colour", "R G B A", "R G B A", V::kColour},
    {Semantic::kColor, "colour", "R G B", "R G B", V::kColour},
    {Semantic::kRgbe, "shared-exponent colour", "R G B E", "R G B", V::kColour},
    {Semantic::kAlpha, "alpha", "A", "A", V::kGrey},
    {Semantic::kDepth, "depth", "Z", "Z", V::kDepth},
    {Semantic::kNormal, "normal", "X Y Z", "X Y Z", V::kNormal},
    {Semantic::kMotion, "motion", "X Y Z", "X Y Z", V::kMotion},
    {Semantic::kLabel, "label", "tag", "tag", V::kLabel},
    {Semantic::kUvAlpha, "alpha basis vectors", "U V", "U V", V::kUv},
    {Semantic::kUvIntensity, "intensity basis vectors", "U V", "U V", V::kUv},
    {Semantic::kBit, "mask", "bit", "bit", V::kBit},
    {Semantic::kCoverage, "coverage", "coverage", "coverage", V::kGrey},
    {Semantic::kRanks, "Cryptomatte ranks", "id0 coverage0 id1 coverage1 ...", "id0 coverage0",
     V::kCryptomatte},
    // Deep: drawn flattened; statistics of its sample count per pixel.
    {Semantic::kDeep, "deep samples", "count, then R G B A Z ZBack id tag per sample", "count",
     V::kDeep},
}};

constexpr bool kinds_in_order() {
    for (std::size_t i = 0; i < kKinds.size(); ++i)
        if (static_cast<std::size_t>(kKinds[i].semantic) != i) return false;
    return true;
}
static_assert(kinds_in_order(), "kKinds must be in Semantic order");
static_assert(kKinds.size() == static_cast<std::size_t>(Semantic::kDeep) + 1,
              "kKinds must have a row for every Semantic");

/// User-buffer contents (the layer labels of EXR files) whose values are not colours.
struct ContentVisual {
    std::string_view label;
    Visual visual;
};
constexpr std::array<ContentVisual, 7> kContents = {{
    {"P", V::kRange},
    {"uv", V::kRange},
    {"Ng", V::kNormal},
    {"time", V::kRange},
    {"samples", V::kRange},
    {"raster_motion", V::kRaster},
    {"blender_vector", V::kRaster},
}};

struct ComponentWords {
    fb::ComponentType component;
    std::string_view words;
};
constexpr std::array<ComponentWords, 6> kComponents = {{
    {fb::ComponentType::kU8, "8-bit unsigned"},
    {fb::ComponentType::kU16, "16-bit unsigned"},
    {fb::ComponentType::kHalf, "16-bit half float"},
    {fb::ComponentType::kFloat, "32-bit float"},
    {fb::ComponentType::kU32, "32-bit unsigned"},
    {fb::ComponentType::kBit, "1-bit"},
}};

constexpr bool components_in_order() {
    for (std::size_t i = 0; i < kComponents.size(); ++i)
        if (static_cast<std::size_t>(kComponents[i].component) != i) return false;
    return true;
}
static_assert(components_in_order(), "kComponents must be in ComponentType order");

}  // namespace

const KindDesc& kind_of(fb::DataTypeId type) {
    return kKinds[static_cast<std::size_t>(fb::data_type(type).semantic)];
}

Visual visual_of(const output::ImageLayer& layer) {
    for (const ContentVisual& c : kContents)
        if (c.label == layer.label) return c.visual;
    return kind_of(layer.image.type).visual;
}

std::vector<std::string_view> words(std::string_view names) {
    std::vector<std::string_view> out;
    while (!names.empty()) {
        const std::size_t space = names.find(' ');
        out.push_back(names.substr(0, space));
        names = space == std::string_view::npos ? std::string_view() : names.substr(space + 1);
    }
    return out;
}

std::string_view component_words(fb::ComponentType c) {
    return kComponents[static_cast<std::size_t>(c)].words;
}

}  // namespace fbtrace::tools
