// Conversions from resolved frame buffers to file data types (SPEC.md §2), in one place.
#pragma once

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
};

/// Converts plane `source` of `set` to `type`. Colour types read RGBA; `a`, `s`, `vta`,
/// `vts`, `bit` read alpha or intensity of it; z, n, m, tag, coverage read their own plane; a
/// user buffer converts with the type's rules. Returns nullopt with `error` set if the plane
/// cannot supply the type.
std::optional<TypedImage> convert(const Plane& source, int width, int height, DataTypeId type,
                                  const ConvertOptions& options, std::string& error);

/// The value written for NaN before any integer type (SPEC.md: NaN and Inf never reach an
/// integer file): NaN -> 0, +Inf -> the type's maximum, -Inf -> 0.
float sanitize(float v);

/// float in 0..1 to an n-bit unsigned integer, round to nearest (after clamping).
std::uint32_t quantize(float v, std::uint32_t max_value);

/// Radiance shared-exponent encoding and decoding (FORMATS.md "RGBE").
void rgbe_encode(const float rgb[3], std::uint8_t out[4]);
void rgbe_decode(const std::uint8_t in[4], float rgb[3]);

/// Rec.709 luma (the intensity of `s` types).
inline float luma(float r, float g, float b) { return 0.2126f * r + 0.7152f * g + 0.0722f * b; }

}  // namespace fbtrace::fb
