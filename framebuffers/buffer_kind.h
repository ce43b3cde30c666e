// The buffer-kind table: everything fbtrace knows about each frame buffer (SPEC.md §1) — its
// components and element type, its `+` and `-` rules, how unsampled pixels are padded, its
// no-hit value, its shader-ABI id and its OpenEXR naming — stated once, row by row.
//
// A new buffer kind is one row here (and a BufferId) plus its sample-side computation in the
// renderer. The plan, the sample block's columns, the resolve, the conversions, the output
// shader views (output/executor.cpp, whose static_asserts tie `abi_id` to FB_BUFFER_*) and the
// EXR writer read it.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "framebuffers/data_type.h"

namespace fbtrace::fb {

/// `-` (no interpolation) or `+` (interpolation) of SPEC.md §1.
enum class Interp : std::uint8_t { kLast = 0, kInterpolate = 1 };

/// What one component of a buffer is held as, from sample to shader view.
enum class Element : std::uint8_t {
    kFloat,        // float32
    kLabel,        // uint32, never through a float
    kDeclared,     // user buffers: kLabel when the declared type is a label (tag), else kFloat
    kRanks,        // Cryptomatte: a uint32 id per sample, float (id, coverage) pairs per pixel
    kDeepRecords,  // deep samples: float records per pixel (labels as their bits), no column
};

/// How the samples of one pixel become its value (SPEC.md §1). "Coupled" rules take the
/// majority object's samples only when coverage is planned.
enum class CombineRule : std::uint8_t {
    kFilteredAverage,   // the pixel filter's weighted average (on labels: kMaximumLabel)
    kLastSample,        // the pixel's last sample, as it is
    kAverageDepth,      // the mean of the hit depths; 0 if none hit
    kLowestDepth,       // the lowest hit depth (coupled)
    kAverageNormal,     // the renormalised mean of the non-null normals
    kLastNormal,        // the last non-null normal (coupled)
    kAverageMotion,     // the mean of the non-null motion vectors
    kLastMotion,        // the last sample's motion (coupled)
    kMaximumLabel,      // the largest label: labels are never averaged
    kMajorityLabel,     // the majority object's label, else the last sample's
    kMajorityCoverage,  // the fraction of the samples on the majority object
    kRankedCoverage,    // Cryptomatte: each id's share of the filter's weights, most first
    kDeepSurfaces,      // deep samples: the filter's samples merged per visible surface
};

/// How an unsampled pixel of a `+` plane is bridged from the sampled corners of its lattice
/// cell (a `-` plane always copies the nearest sampled pixel).
enum class PadRule : std::uint8_t {
    kNearest,          // copy the nearest sampled pixel
    kBilinear,         // bilinear over the corners (on labels: kMaximum)
    kBilinearHits,     // bilinear over the corners that hit (value > 0)
    kBilinearNonNull,  // bilinear over the corners whose vector is not (0, 0, 0)
    kBilinearUnit,     // kBilinearNonNull renormalised; the nearest pixel if they cancel
    kMaximum,          // the largest label among the corners
};

/// One row of the buffer-kind table.
struct BufferKind {
    BufferId id;
    std::string_view name;  // mental ray's keyword: "rgba", "z", ..., "fb7"
    int components;         // per pixel; 0: from the declared type (user buffers)
    Element element;
    CombineRule minus;           // the `-` rule
    CombineRule plus;            // the `+` rule
    PadRule pad;                 // bridging an unsampled pixel of a `+` plane
    Interp default_mode;         // the mode of a type item that names no sign (user: as declared)
    float no_hit;                // every component of a sample whose ray hits nothing
    bool sampled;                // has a sample column (coverage is found from tag and z instead)
    int abi_id;                  // FbBufferKind (output/fbtrace_shader.h)
    std::string_view exr_layer;  // EXR channel prefix ("": bare R G B A); user buffers whose
                                 // content is not "material" take the content's name
    std::string_view exr_convention;  // EXR metadata text ("": the user content's meaning)
    bool shader_writable;  // an output shader may change it (fbtrace_shader.h: every buffer)
};

/// The table, in BufferId order (a function so that the rows can name the enumerators bare).
constexpr std::array<BufferKind, kBufferCount> make_buffer_kinds() {
    using enum BufferId;
    using enum Element;
    using enum CombineRule;
    using enum PadRule;
    using enum Interp;
    constexpr std::string_view kColourText =
        "linear colour; alpha associated (colour premultiplied by alpha); no hit: 0 0 0 0";
    constexpr std::string_view kDepthText =
        "depth: positive distance along the camera's view axis (-Z in camera space), scene "
        "units; no hit: 0";
    constexpr std::string_view kNormalText =
        "unit normal of the frontmost surface facing the ray, world space; no hit: 0 0 0";
    constexpr std::string_view kMotionText =
        "motion of the hit point over the whole motion interval 0..1, world space, scene "
        "units; no hit or static: 0 0 0";
    constexpr std::string_view kLabelText =
        "32-bit unsigned label of the frontmost object; no hit: 0";
    constexpr std::string_view kCoverageText =
        "fraction 0..1 of the pixel's samples on its majority object; no hit: 0";
    constexpr std::string_view kUserText = "";  // the content's meaning (content_meaning)
    constexpr std::string_view kRanksText =
        "Cryptomatte 1.2 ranks: (id, coverage) pairs, most coverage first; id = "
        "MurmurHash3_x86_32 of the name as float32 (exponent clamped to 1..254); coverage = "
        "the id's share of the pixel filter's weights over every sample (misses count, with "
        "no id); unused ranks: 0 0";
    // id, name, components, element, `-`, `+`, pad, default mode, no hit, sampled, ABI id,
    // EXR layer, EXR text, shader may write.
    std::array<BufferKind, kBufferCount> rows = {{
        {kRgba, "rgba", 4, kFloat, kLastSample, kFilteredAverage, kBilinear, kInterpolate, 0.0f,
         true, 0, "", kColourText, true},
        {kZ, "z", 1, kFloat, kLowestDepth, kAverageDepth, kBilinearHits, kLast, 0.0f, true, 1, "Z",
         kDepthText, true},
        {kN, "n", 3, kFloat, kLastNormal, kAverageNormal, kBilinearUnit, kLast, 0.0f, true, 2, "N",
         kNormalText, true},
        {kM, "m", 3, kFloat, kLastMotion, kAverageMotion, kBilinearNonNull, kLast, 0.0f, true, 3,
         "motion", kMotionText, true},
        {kTag, "tag", 1, kLabel, kMajorityLabel, kMaximumLabel, kMaximum, kLast, 0.0f, true, 4,
         "tag", kLabelText, true},
        // One meaning in both modes (the frame buffer set keeps one plane); found from the
        // samples' tags and depths, so it has no sample column of its own.
        {kCoverage, "coverage", 1, kFloat, kMajorityCoverage, kMajorityCoverage, kNearest, kLast,
         0.0f, false, 5, "coverage", kCoverageText, true},
    }};
    // fb0–fb7 differ only in name and ABI id: components, element and the EXR text come from
    // each one's declared type and content.
    constexpr std::array<std::string_view, kUserBufferCount> kUserNames = {
        "fb0", "fb1", "fb2", "fb3", "fb4", "fb5", "fb6", "fb7"};
    for (int n = 0; n < kUserBufferCount; ++n) {
        const BufferId id = user_buffer(n);
        const std::string_view name = kUserNames[static_cast<std::size_t>(n)];
        const int abi_id = index_of(id);  // FB_BUFFER_USER0 + n (executor.cpp asserts it)
        rows[static_cast<std::size_t>(index_of(id))] = {
            id,           name, 0,    kDeclared, kLastSample, kFilteredAverage, kBilinear,
            kInterpolate, 0.0f, true, abi_id,    name,        kUserText,        true};
    }
    // Cryptomatte layers: components from the plan (2 x ranks). Object and material ids have
    // sample columns; labels are read from the tag column. One meaning in both modes.
    const auto crypto_row = [&](BufferId id, std::string_view name, bool sampled, int abi_id,
                                std::string_view layer) {
        rows[static_cast<std::size_t>(index_of(id))] = {
            id,    name, 0,       kRanks, kRankedCoverage, kRankedCoverage, kNearest,
            kLast, 0.0f, sampled, abi_id, layer,           kRanksText,      true};
    };
    crypto_row(kCryptoObject, "crypto_object", true, 14, "CryptoObject");
    crypto_row(kCryptoMaterial, "crypto_material", true, 15, "CryptoMaterial");
    crypto_row(kCryptoLabel, "crypto_label", false, 16, "CryptoLabel");
    constexpr std::string_view kDeepText =
        "deep scanline samples, one per visible surface front to back: the samples of one "
        "instance at nearby depths merged, Z ZBack their nearest and farthest depth, R G B A "
        "such that compositing the samples front to back (over) gives the +rgba pixel; id = "
        "the instance's Cryptomatte id; tag = its label; no hit: no sample";
    rows[index_of(kDeep)] = {kDeep,         "deep",        0,        Element::kDeepRecords,
                             kDeepSurfaces, kDeepSurfaces, kNearest, kLast,
                             0.0f,          false,         17,       "",
                             kDeepText,     true};
    return rows;
}

/// Every buffer kind, in BufferId order.
inline constexpr std::array<BufferKind, kBufferCount> kBufferKinds = make_buffer_kinds();

constexpr bool buffer_kinds_in_order() {
    for (int i = 0; i < kBufferCount; ++i)
        if (index_of(kBufferKinds[static_cast<std::size_t>(i)].id) != i) return false;
    return true;
}
static_assert(buffer_kinds_in_order(), "kBufferKinds must be in BufferId order");

/// The row of buffer `b`.
constexpr const BufferKind& buffer_kind(BufferId b) {
    return kBufferKinds[static_cast<std::size_t>(index_of(b))];
}

/// Whether `b`'s `+` and `-` rules agree (coverage): the frame buffer set keeps one plane for
/// both modes.
constexpr bool one_plane_for_both_modes(BufferId b) {
    return buffer_kind(b).plus == buffer_kind(b).minus;
}

/// The rule that resolves a plane of `b` in `mode`; `labels`: the plane holds uint32 labels,
/// which are never averaged (a filtered average becomes the maximum label).
constexpr CombineRule combine_rule(BufferId b, Interp mode, bool labels) {
    const BufferKind& kind = buffer_kind(b);
    const CombineRule rule = mode == Interp::kInterpolate ? kind.plus : kind.minus;
    if (labels && rule == CombineRule::kFilteredAverage) return CombineRule::kMaximumLabel;
    return rule;
}

/// How an unsampled pixel of a plane of `b` in `mode` is filled (labels as for combine_rule).
constexpr PadRule pad_rule(BufferId b, Interp mode, bool labels) {
    if (mode == Interp::kLast) return PadRule::kNearest;
    const PadRule rule = buffer_kind(b).pad;
    if (labels && rule == PadRule::kBilinear) return PadRule::kMaximum;
    return rule;
}

/// EXR metadata text for the rgba buffer written as a type other than colour (a*, rgbe); the
/// row's own text otherwise.
std::string_view rgba_convention(Semantic semantic);

}  // namespace fbtrace::fb
