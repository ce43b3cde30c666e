// Conversions from resolved frame buffers to file data types (SPEC.md §2), in one place.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "framebuffers/frame_buffer_set.h"
#include "framebuffers/typed_image.h"

namespace fbtrace::fb {

enum class ColorClip : std::uint8_t { kRgb, kAlpha, kRaw };

/// The options block's conversion settings (SPEC.md §2).
struct ConvertOptions {
    ColorClip colorclip = ColorClip::kRgb;
    bool premultiply = true;
    float gamma = 1.0f;
    bool dither = false;
    bool desaturate = false;
    int ranks = 0;  // Cryptomatte types: the (id, coverage) pairs written; 0: all the plane has
    bool rank_data = false;  // ... followed by kRankData values per rank (the plane has them)

    bool operator==(const ConvertOptions&) const = default;
};

/// Converts plane `source` (width × height pixels) to `type`. The plane is read by its
/// component count, whatever buffer it came from: 4 = premultiplied RGBA, 3 = RGB or XYZ,
/// 2 = UV, 1 = a scalar. Colour types read RGB(A) (3: alpha 1; 1: grey, alpha 1); `a` and
/// `bit` read alpha (4) or the scalar (1); `s` is `a` (the image is of type `a`: the seed's
/// synonyms give the same files); `vta`/`vts` differentiate alpha/intensity (Rec.709 luma),
/// or take a 2-component plane as the vectors themselves; z, coverage (1), n, m (3) copy
/// floats; tag needs an integer plane and copies its labels. Returns nullopt with `error` set
/// if the plane cannot supply the type.
std::optional<TypedImage> convert(const Plane& source, int width, int height, DataTypeId type,
                                  const ConvertOptions& options, std::string& error);
/// convert() into `out`, reusing its storage (no fresh pages when it is large enough); rows in
/// parallel on the current TBB arena, the same bytes for any thread count. False with `error`
/// set (and `out` unspecified) where convert() gives nullopt.
bool convert_into(const Plane& source, int width, int height, DataTypeId type,
                  const ConvertOptions& options, TypedImage& out, std::string& error);

/// The inverse for readers and converters: a typed image as a canonical plane. Colour types
/// give 4 components (alpha 1 for rgb* and rgbe; rgbe decoded); 8/16-bit values become v/max,
/// half becomes float; `a`, `bit` (0/1), z, coverage give 1 component; n, m 3; vta/vts
/// give 2 components holding the vectors d = 2·v/65535 − 1; tag gives an integer plane. The
/// plane's buffer is the type's buffer, its mode `+` for the rgba buffer and `-` otherwise.
std::optional<Plane> to_plane(const TypedImage& image, std::string& error);

/// Makes a value safe for an integer type (SPEC.md: NaN and Inf never reach an integer
/// file): NaN -> 0, +Inf -> the largest float (every clip then takes it to the type's
/// maximum), -Inf -> 0; finite values unchanged. Inline: it runs for every converted value.
inline float sanitize(float v) {
    if (std::isnan(v)) return 0.0f;
    if (std::isinf(v)) return v > 0.0f ? std::numeric_limits<float>::max() : 0.0f;
    return v;
}

/// As quantize() below, with a dither offset in LSB units (-0.5..0.5) added before rounding.
inline std::uint32_t quantize(float v, std::uint32_t max_value, float dither) {
    const float top = static_cast<float>(max_value);
    const float unit = std::clamp(sanitize(v), 0.0f, 1.0f);
    // Float arithmetic on purpose: it lands the float nearest to each half-step exactly on the
    // half-step, which then rounds up.
    const float rounded = std::floor(unit * top + 0.5f + dither);
    return static_cast<std::uint32_t>(std::clamp(rounded, 0.0f, top));
}

/// float in 0..1 to an integer 0..max_value (max_value <= 65535): sanitize, clamp, then
/// round to nearest (half-steps round up).
inline std::uint32_t quantize(float v, std::uint32_t max_value) {
    return quantize(v, max_value, 0.0f);
}

/// The ordered-dither offset of pixel (x, y), in LSB units: a 16 × 16 Bayer pattern whose
/// thresholds (k + 0.5)/256 − 0.5 are symmetric about 0, so a flat image keeps its mean. The
/// same offset serves every channel of a pixel, so premultiplied colour stays <= alpha.
float dither_offset(int x, int y);

/// Radiance shared-exponent encoding (FORMATS.md "RGBE"): negative and NaN components count
/// as 0, v = max(R,G,B) < 1e-32 gives 0,0,0,0; values beyond the largest exponent saturate.
void rgbe_encode(const float rgb[3], std::uint8_t out[4]);
/// Radiance decoding: (m + 0.5)·2^(E−136); E = 0 is black.
void rgbe_decode(const std::uint8_t in[4], float rgb[3]);

/// Rec.709 luma (the intensity that `vts` differentiates).
inline float luma(float r, float g, float b) {
    return 0.2126f * r + 0.7152f * g + 0.0722f * b;
}

}  // namespace fbtrace::fb
