// The data-type table of mental ray's output statements (seed table, SPEC.md §2).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace fbtrace::fb {

/// Every frame buffer of SPEC.md §1.
enum class BufferId : std::uint8_t {
    kRgba,
    kZ,
    kN,
    kM,
    kTag,
    kCoverage,
    kFb0,
    kFb1,
    kFb2,
    kFb3,
    kFb4,
    kFb5,
    kFb6,
    kFb7,
    // Cryptomatte layers (fbtrace, beyond mental ray): per pixel the ranked (id, coverage)
    // pairs of the instances, materials or labels its samples saw (framebuffers/cryptomatte.h).
    kCryptoObject,
    kCryptoMaterial,
    kCryptoLabel,
    // Deep samples (fbtrace): per pixel up to kDeepSurfaces visible surfaces, front to back.
    kDeep,
};
inline constexpr int kBufferCount = 18;
inline constexpr int kUserBufferCount = 8;

inline constexpr int index_of(BufferId b) {
    return static_cast<int>(b);
}
inline constexpr BufferId user_buffer(int n) {
    return static_cast<BufferId>(static_cast<int>(BufferId::kFb0) + n);
}
inline constexpr bool is_user_buffer(BufferId b) {
    return b >= BufferId::kFb0 && b <= BufferId::kFb7;
}
inline constexpr bool is_cryptomatte(BufferId b) {
    return b >= BufferId::kCryptoObject && b <= BufferId::kCryptoLabel;
}
inline constexpr int user_index(BufferId b) {
    return static_cast<int>(b) - static_cast<int>(BufferId::kFb0);
}

/// Every data type of the seed's table, plus the half-float types of mental ray 3.4+.
enum class DataTypeId : std::uint8_t {
    kRgba,
    kRgba16,
    kRgbaFp,
    kRgbaH,
    kRgb,
    kRgb16,
    kRgbFp,
    kRgbH,
    kRgbe,
    kA,
    kA16,
    kAFp,
    kS,
    kS16,
    kSFp,
    kZ,
    kN,
    kM,
    kTag,
    kVta,
    kVts,
    kBit,
    kCoverage,
    kCryptoObject,  // fbtrace: Cryptomatte ranks of the placed instances' names
    kCryptoMaterial,
    kCryptoLabel,
    kDeep,  // fbtrace: OpenEXR deep samples, one per visible surface
};
inline constexpr int kDataTypeCount = 27;

/// How one component is stored in a file or converted image.
enum class ComponentType : std::uint8_t { kU8, kU16, kHalf, kFloat, kU32, kBit };

/// Bytes per component in a converted image (a bit is held in one byte until a format packs it).
int component_bytes(ComponentType t);

/// What the components mean; drives conversion.
enum class Semantic : std::uint8_t {
    kColorAlpha,   // R G B A
    kColor,        // R G B
    kRgbe,         // shared-exponent R G B E
    kAlpha,        // A
    kDepth,        // positive camera depth, 0 = no hit
    kNormal,       // X Y Z
    kMotion,       // X Y Z
    kLabel,        // 32-bit unsigned integer
    kUvAlpha,      // bump basis (du, dv) of alpha
    kUvIntensity,  // bump basis (du, dv) of intensity
    kBit,          // 1 where alpha > 0
    kCoverage,     // 0..1
    kRanks,        // Cryptomatte: (id, coverage) pairs, most coverage first; 2 x ranks floats
    kDeep,         // deep samples: a count, then R G B A Z ZBack id label per surface
};

/// Precision a buffer must keep so that every output that reads it gets what it asks for.
enum class Precision : std::uint8_t { k8, k16, kHalf, kFloat };

/// One row of the data-type table.
struct DataTypeDesc {
    DataTypeId id;
    std::string_view name;  // exactly mental ray's keyword
    int components;         // 0: the image's own (Cryptomatte: 2 x its ranks)
    int bits;               // per component
    ComponentType component;
    Semantic semantic;
    BufferId buffer;  // the main frame buffer this type is converted from
    Precision precision;
};

/// The whole table, in DataTypeId order.
std::span<const DataTypeDesc> data_types();
/// One row.
const DataTypeDesc& data_type(DataTypeId id);
/// The type whose values and files `id` gives: a, a_16, a_fp for their synonyms s, s_16, s_fp
/// (the seed's table), `id` itself for every other type.
DataTypeId canonical_type(DataTypeId id);
/// Looks a keyword up ("rgba_16", "z", ...); nullopt if unknown.
std::optional<DataTypeId> find_data_type(std::string_view name);

}  // namespace fbtrace::fb
