// The data-type table of mental ray's output statements (seed table, SPEC.md §2).
#include "framebuffers/data_type.h"

#include <array>

namespace fbtrace::fb {
namespace {

using C = ComponentType;
using S = Semantic;
using B = BufferId;
using P = Precision;

// Component counts and bits as in the seed's table; the half types are mental ray 3.4's.
constexpr std::array<DataTypeDesc, kDataTypeCount> kTable = {{
    {DataTypeId::kRgba, "rgba", 4, 8, C::kU8, S::kColorAlpha, B::kRgba, P::k8},
    {DataTypeId::kRgba16, "rgba_16", 4, 16, C::kU16, S::kColorAlpha, B::kRgba, P::k16},
    {DataTypeId::kRgbaFp, "rgba_fp", 4, 32, C::kFloat, S::kColorAlpha, B::kRgba, P::kFloat},
    {DataTypeId::kRgbaH, "rgba_h", 4, 16, C::kHalf, S::kColorAlpha, B::kRgba, P::kHalf},
    {DataTypeId::kRgb, "rgb", 3, 8, C::kU8, S::kColor, B::kRgba, P::k8},
    {DataTypeId::kRgb16, "rgb_16", 3, 16, C::kU16, S::kColor, B::kRgba, P::k16},
    {DataTypeId::kRgbFp, "rgb_fp", 3, 32, C::kFloat, S::kColor, B::kRgba, P::kFloat},
    {DataTypeId::kRgbH, "rgb_h", 3, 16, C::kHalf, S::kColor, B::kRgba, P::kHalf},
    {DataTypeId::kRgbe, "rgbe", 4, 8, C::kU8, S::kRgbe, B::kRgba, P::kFloat},
    {DataTypeId::kA, "a", 1, 8, C::kU8, S::kAlpha, B::kRgba, P::k8},
    {DataTypeId::kA16, "a_16", 1, 16, C::kU16, S::kAlpha, B::kRgba, P::k16},
    {DataTypeId::kAFp, "a_fp", 1, 32, C::kFloat, S::kAlpha, B::kRgba, P::kFloat},
    {DataTypeId::kS, "s", 1, 8, C::kU8, S::kAlpha, B::kRgba, P::k8},
    {DataTypeId::kS16, "s_16", 1, 16, C::kU16, S::kAlpha, B::kRgba, P::k16},
    {DataTypeId::kSFp, "s_fp", 1, 32, C::kFloat, S::kAlpha, B::kRgba, P::kFloat},
    {DataTypeId::kZ, "z", 1, 32, C::kFloat, S::kDepth, B::kZ, P::kFloat},
    {DataTypeId::kN, "n", 3, 32, C::kFloat, S::kNormal, B::kN, P::kFloat},
    {DataTypeId::kM, "m", 3, 32, C::kFloat, S::kMotion, B::kM, P::kFloat},
    {DataTypeId::kTag, "tag", 1, 32, C::kU32, S::kLabel, B::kTag, P::kFloat},
    {DataTypeId::kVta, "vta", 2, 16, C::kU16, S::kUvAlpha, B::kRgba, P::k16},
    {DataTypeId::kVts, "vts", 2, 16, C::kU16, S::kUvIntensity, B::kRgba, P::k16},
    {DataTypeId::kBit, "bit", 1, 1, C::kBit, S::kBit, B::kRgba, P::k8},
    {DataTypeId::kCoverage, "coverage", 1, 32, C::kFloat, S::kCoverage, B::kCoverage, P::kFloat},
    // fbtrace's Cryptomatte layers: as many (id, coverage) pairs as the statement's `ranks`.
    {DataTypeId::kCryptoObject, "crypto_object", 0, 32, C::kFloat, S::kRanks, B::kCryptoObject,
     P::kFloat},
    {DataTypeId::kCryptoMaterial, "crypto_material", 0, 32, C::kFloat, S::kRanks,
     B::kCryptoMaterial, P::kFloat},
    {DataTypeId::kCryptoLabel, "crypto_label", 0, 32, C::kFloat, S::kRanks, B::kCryptoLabel,
     P::kFloat},
    // fbtrace's deep samples: the deep buffer's layout (plan.h, kDeepComponents).
    {DataTypeId::kDeep, "deep", 0, 32, C::kFloat, S::kDeep, B::kDeep, P::kFloat},
}};

constexpr bool table_in_order() {
    for (int i = 0; i < kDataTypeCount; ++i)
        if (static_cast<int>(kTable[i].id) != i) return false;
    return true;
}
static_assert(table_in_order(), "kTable must be in DataTypeId order");

// The seed's table: s, s_16 and s_fp are "synonymous with" a, a_16 and a_fp. A synonym keeps
// its keyword (statements, --list-types) and writes the files of the type it stands for.
struct Synonym {
    DataTypeId name;
    DataTypeId same_as;
};
constexpr std::array<Synonym, 3> kSynonyms = {{
    {DataTypeId::kS, DataTypeId::kA},
    {DataTypeId::kS16, DataTypeId::kA16},
    {DataTypeId::kSFp, DataTypeId::kAFp},
}};

constexpr bool synonyms_match() {
    for (const Synonym& s : kSynonyms) {
        const DataTypeDesc& d = kTable[static_cast<int>(s.name)];
        const DataTypeDesc& t = kTable[static_cast<int>(s.same_as)];
        if (t.components != d.components || t.bits != d.bits || t.component != d.component ||
            t.semantic != d.semantic || t.buffer != d.buffer || t.precision != d.precision)
            return false;
    }
    return true;
}
static_assert(synonyms_match(), "a synonym must be a row like the type it stands for");

}  // namespace

int component_bytes(ComponentType t) {
    switch (t) {
        case ComponentType::kU8:
        case ComponentType::kBit:
            return 1;
        case ComponentType::kU16:
        case ComponentType::kHalf:
            return 2;
        case ComponentType::kFloat:
        case ComponentType::kU32:
            return 4;
    }
    return 1;
}

std::span<const DataTypeDesc> data_types() {
    return kTable;
}

const DataTypeDesc& data_type(DataTypeId id) {
    return kTable[static_cast<int>(id)];
}

DataTypeId canonical_type(DataTypeId id) {
    for (const Synonym& s : kSynonyms)
        if (s.name == id) return s.same_as;
    return id;
}

std::optional<DataTypeId> find_data_type(std::string_view name) {
    for (const DataTypeDesc& d : kTable)
        if (d.name == name) return d.id;
    return std::nullopt;
}

}  // namespace fbtrace::fb
