// Plan: which frame buffers a render computes, in which +/- modes and at which precision.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "framebuffers/buffer_kind.h"
#include "framebuffers/cryptomatte.h"
#include "framebuffers/data_type.h"

namespace fbtrace::fb {

/// What a user frame buffer holds per sample (SCENE.md, string option "fbN content").
enum class UserContent : std::uint8_t {
    kMaterial,  // the material's "fbN" parameter (the default)
    kAlbedo,
    kDiffuse,
    kSpecular,
    kShadow,
    kP,
    kUv,
    kNg,
    kInstance,
    kPrimitive,
    kTime,
    kSamples,
    kRasterMotion,   // Nuke's motion channels: forward.u forward.v backward.u backward.v
    kBlenderVector,  // Blender's Vector pass: X Y Z W
};
/// How many contents there are (UserContent runs from 0 to kUserContentCount - 1).
inline constexpr int kUserContentCount = static_cast<int>(UserContent::kBlenderVector) + 1;
/// Whether a content is raster motion for compositors (a 4-component float type holds it).
constexpr bool is_raster_motion(UserContent c) {
    return c == UserContent::kRasterMotion || c == UserContent::kBlenderVector;
}
std::optional<UserContent> find_user_content(std::string_view name);
std::string_view name_of(UserContent c);
/// What a content's values are (docs/semantics.md "User buffer contents"; EXR metadata text).
std::string_view content_meaning(UserContent c);

/// A `frame buffer N "[+-]type"` declaration of the options block with its content.
struct UserBufferDecl {
    bool declared = false;
    DataTypeId type = DataTypeId::kRgbaFp;
    Interp mode = Interp::kInterpolate;
    UserContent content = UserContent::kMaterial;
};
using UserBufferDecls = std::array<UserBufferDecl, kUserBufferCount>;

/// Pixel filters of the options block (SPEC.md §4).
enum class FilterKind : std::uint8_t { kBox, kTriangle, kGauss, kMitchell, kLanczos };
std::optional<FilterKind> find_filter(std::string_view name);
std::string_view name_of(FilterKind k);
/// Default full width of a filter when the scene gives none.
float default_filter_width(FilterKind k);

struct FilterDesc {
    FilterKind kind = FilterKind::kBox;
    float width = 1.0f;
    float height = 1.0f;
};

/// The plan of one buffer.
struct BufferPlan {
    std::array<bool, 2> modes{};  // indexed by Interp: which resolves are wanted
    Precision precision = Precision::k8;
    int components = 0;
    bool integer = false;  // labels: uint32 end to end
    bool planned() const { return modes[0] || modes[1]; }
};

/// What the renderer must compute per sample for a plan.
struct SampleChannels {
    bool color = true;  // lit RGB (alpha is always known)
    bool z = false;
    bool n = false;
    bool m = false;
    bool tag = false;
    bool instance = false;  // Cryptomatte object ids (index + 1 of Plan::crypto's names)
    bool material = false;  // Cryptomatte material ids
    std::array<bool, kUserBufferCount> user{};
    /// `fbtrace --keep-samples`: every sample's position and time are recorded too, for the
    /// samples file (docs/samples-file.md). Never set by a plan.
    bool kept = false;

    /// Whether buffer `b` needs a sample column (rgba always has one: alpha is always known).
    bool wants(BufferId b) const;
};

/// Which buffers exist and how they resolve. RGBA always exists.
struct Plan {
    std::array<BufferPlan, kBufferCount> buffers{};
    UserBufferDecls user{};
    FilterDesc filter;
    /// False when no output reads lit colour: rgba then holds black with correct alpha.
    bool lighting = true;
    /// Cryptomatte layers by crypto_layer(): the names and ids a sample's id column indexes
    /// (object: placed instances, material: the world's materials; label: the scene's labels,
    /// for the manifest; the resolve hashes a label's name itself). Filled once the world is
    /// built (render::fill_crypto_names).
    std::array<CryptoNames, 3> crypto;
    /// Cryptomatte layers by crypto_layer(): the ranks kept (the most any statement asks) and
    /// whether each rank also keeps its id's depth, normal and motion (`rankdata`).
    std::array<int, 3> crypto_ranks{};
    std::array<bool, 3> crypto_data{};

    const BufferPlan& operator[](BufferId b) const { return buffers[index_of(b)]; }
    BufferPlan& operator[](BufferId b) { return buffers[index_of(b)]; }
    bool planned(BufferId b) const { return (*this)[b].planned(); }

    /// Marks buffer `b` as wanted in `mode` at (at least) precision `p`.
    void request(BufferId b, Interp mode, Precision p);
    /// A Cryptomatte layer with (at least) `ranks` (id, coverage) pairs per pixel, and with
    /// kRankData values per rank when `data`.
    void request_ranks(BufferId b, int ranks, bool data = false);

    SampleChannels channels() const;
};

/// Components of a buffer per pixel: the table's for the main ones, the declared type's for
/// user buffers.
int buffer_components(BufferId b, const UserBufferDecls& user);
/// Whether a buffer holds uint32 labels: the table's element, or the user buffer's type.
bool buffer_is_integer(BufferId b, const UserBufferDecls& user);
/// The index of Cryptomatte layer `b` in Plan::crypto: object 0, material 1, label 2.
inline int crypto_layer(BufferId b) {
    return index_of(b) - index_of(BufferId::kCryptoObject);
}
/// Cryptomatte ranks of a statement that names none (the specification's suggestion), and
/// the most a statement may ask for.
inline constexpr int kDefaultRanks = 6;
inline constexpr int kMaxRanks = 32;
/// The deep buffer: per pixel a count, then up to kDeepSurfaces records of kDeepRecord floats
/// (R G B A Z ZBack id label; the label as its uint32 bits).
/// `rankdata`: after a Cryptomatte plane's pairs, per rank its id's depth, normal and motion.
inline constexpr int kRankData = 7;
inline constexpr int kDeepSurfaces = 8;
inline constexpr int kDeepRecord = 8;
inline constexpr int kDeepComponents = 1 + kDeepSurfaces * kDeepRecord;
/// The buffer's keyword ("rgba", "z", ..., "fb7").
std::string_view buffer_name(BufferId b);

}  // namespace fbtrace::fb
