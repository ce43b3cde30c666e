// Conversions from resolved frame buffers to file data types and back (SPEC.md §2).
//
// Integer colour types (rgba, rgb and their 16-bit variants) go through, in this order:
// sanitize (NaN, Inf) -> colorclip/desaturate on the premultiplied colour -> premultiply off:
// divide by alpha where alpha > 0, then clip again -> gamma v^(1/g) on colour -> dither ->
// round to nearest. s, s_16, s_fp are a, a_16, a_fp (the seed's synonyms) and convert to them.
// `_fp` and `_h` types only honour `premultiply off`: no clip, no gamma, no dither, NaN and Inf
// kept. rgbe is an HDR type: premultiply honoured, no clip, gamma or dither. Alpha is never
// gamma-corrected.
#include "framebuffers/convert.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "framebuffers/base/checked.h"

namespace fbtrace::fb {
namespace {

constexpr float kFloatMax = std::numeric_limits<float>::max();
constexpr std::uint32_t kU16Max = 65535;

struct Rgba {
    float r = 0.0f;
    float g = 0.0f;
    float b = 0.0f;
    float a = 0.0f;
};

float max3(const Rgba& c) {
    return std::max({c.r, c.g, c.b});
}

/// A float plane read by pixel.
struct Source {
    const Plane& plane;
    int width;
    int height;

    int components() const { return plane.components; }
    float at(int x, int y, int c) const {
        return plane.values[plane.index(width, x, y) + static_cast<std::size_t>(c)];
    }
    /// RGBA by component count: 4 as is, 3 with alpha 1, 2 as (u, v, 0, 1), 1 as opaque grey.
    Rgba rgba(int x, int y) const {
        switch (components()) {
            case 4:
                return {at(x, y, 0), at(x, y, 1), at(x, y, 2), at(x, y, 3)};
            case 3:
                return {at(x, y, 0), at(x, y, 1), at(x, y, 2), 1.0f};
            case 2:
                return {at(x, y, 0), at(x, y, 1), 0.0f, 1.0f};
            default:
                return {at(x, y, 0), at(x, y, 0), at(x, y, 0), 1.0f};
        }
    }
    /// Alpha of a 4-component plane, the value of a 1-component one.
    float alpha(int x, int y) const { return at(x, y, components() == 4 ? 3 : 0); }
    /// Luma of RGB, the value of a 1-component plane.
    float intensity(int x, int y) const {
        if (components() == 1) return at(x, y, 0);
        return luma(at(x, y, 0), at(x, y, 1), at(x, y, 2));
    }
};

bool is_integer(ComponentType t) {
    return t == ComponentType::kU8 || t == ComponentType::kU16;
}

std::uint32_t max_of(ComponentType t) {
    return t == ComponentType::kU8 ? 255u : kU16Max;
}

Rgba sanitized(Rgba c) {
    return {sanitize(c.r), sanitize(c.g), sanitize(c.b), sanitize(c.a)};
}

Rgba unpremultiplied(Rgba c) {
    // Alpha 0 (or NaN): leave the colour as it is, never divide by zero.
    if (c.a > 0.0f) {
        c.r /= c.a;
        c.g /= c.a;
        c.b /= c.a;
    }
    return c;
}

/// RGB to 0..limit: negatives to 0; above the limit either per channel or, with desaturate,
/// the whole colour scaled so that its largest component is the limit (hue kept).
Rgba limit_rgb(Rgba c, float limit, bool desaturate) {
    c.r = std::max(c.r, 0.0f);
    c.g = std::max(c.g, 0.0f);
    c.b = std::max(c.b, 0.0f);
    const float largest = max3(c);
    if (largest <= limit) return c;
    const float scale = desaturate ? limit / largest : 1.0f;
    c.r = std::min(c.r * scale, limit);
    c.g = std::min(c.g * scale, limit);
    c.b = std::min(c.b * scale, limit);
    return c;
}

/// The colour an integer type stores, before gamma: every channel ends in 0..1.
Rgba clipped(Rgba c, const ConvertOptions& options) {
    c = sanitized(c);
    switch (options.colorclip) {
        case ColorClip::kRgb:
            c = limit_rgb(c, 1.0f, options.desaturate);
            c.a = std::clamp(c.a, max3(c), 1.0f);
            break;
        case ColorClip::kAlpha:
            c.a = std::clamp(c.a, 0.0f, 1.0f);
            c = limit_rgb(c, c.a, options.desaturate);
            break;
        case ColorClip::kRaw:
            c = limit_rgb(c, 1.0f, options.desaturate);
            c.a = std::clamp(c.a, 0.0f, 1.0f);
            break;
    }
    // Clip in premultiplied space, where RGB <= A holds; dividing can still exceed 1 (raw).
    if (!options.premultiply) c = limit_rgb(unpremultiplied(c), 1.0f, options.desaturate);
    return c;
}

float gamma_encoded(float v, float gamma) {
    return gamma == 1.0f ? v : std::pow(v, 1.0f / gamma);
}

/// Writes 0..1 values of an integer image with its dither (if on).
struct IntegerWriter {
    TypedImage& out;
    const ConvertOptions& options;
    std::uint32_t max = max_of(out.component());

    void put(int x, int y, int c, float v) const {
        const float offset = options.dither ? dither_offset(x, y) : 0.0f;
        out.set_uint(x, y, c, quantize(v, max, offset));
    }
};

using ConvertFn = void (*)(const Source&, const ConvertOptions&, TypedImage&);

// rgba, rgb (and their 16-bit, fp and half variants).
void convert_color(const Source& src, const ConvertOptions& options, TypedImage& out) {
    const int components = out.components();
    if (is_integer(out.component())) {
        const IntegerWriter writer{out, options};
        for (int y = 0; y < src.height; ++y)
            for (int x = 0; x < src.width; ++x) {
                const Rgba c = clipped(src.rgba(x, y), options);
                writer.put(x, y, 0, gamma_encoded(c.r, options.gamma));
                writer.put(x, y, 1, gamma_encoded(c.g, options.gamma));
                writer.put(x, y, 2, gamma_encoded(c.b, options.gamma));
                if (components == 4) writer.put(x, y, 3, c.a);
            }
        return;
    }
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < src.width; ++x) {
            Rgba c = src.rgba(x, y);
            if (!options.premultiply) c = unpremultiplied(c);
            out.set_float(x, y, 0, c.r);
            out.set_float(x, y, 1, c.g);
            out.set_float(x, y, 2, c.b);
            if (components == 4) out.set_float(x, y, 3, c.a);
        }
}

void convert_rgbe(const Source& src, const ConvertOptions& options, TypedImage& out) {
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < src.width; ++x) {
            Rgba c = sanitized(src.rgba(x, y));
            if (!options.premultiply) c = unpremultiplied(c);
            const float rgb[3] = {c.r, c.g, c.b};
            std::uint8_t bytes[4];
            rgbe_encode(rgb, bytes);
            for (int i = 0; i < 4; ++i)
                out.set_uint(x, y, i, bytes[i]);
        }
}

void convert_alpha(const Source& src, const ConvertOptions& options, TypedImage& out) {
    const bool integer = is_integer(out.component());
    const IntegerWriter writer{out, options};
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < src.width; ++x) {
            if (!integer) {
                out.set_float(x, y, 0, src.alpha(x, y));
            } else if (src.components() == 4) {
                // The same alpha an rgba file of this render would hold (colorclip rgb may
                // raise it to max(R,G,B)).
                writer.put(x, y, 0, clipped(src.rgba(x, y), options).a);
            } else {
                writer.put(x, y, 0, std::clamp(sanitize(src.alpha(x, y)), 0.0f, 1.0f));
            }
        }
}

// z, n, m, coverage: the plane's floats as they are (same layout as the typed image).
void convert_copy(const Source& src, const ConvertOptions&, TypedImage& out) {
    std::memcpy(out.bytes.data(), src.plane.values.data(), src.plane.values.size() * sizeof(float));
}

void convert_label(const Source& src, const ConvertOptions&, TypedImage& out) {
    // Integers end to end: uint32 plane to uint32 image, never through a float.
    std::memcpy(out.bytes.data(), src.plane.labels.data(),
                src.plane.labels.size() * sizeof(std::uint32_t));
}

// Our decision (SPEC.md §2 is silent on the mapping): the bump basis (du, dv) of a field f is
// the forward difference to the right neighbour and to the upward neighbour (row y + 1; row 0
// is the bottom), the neighbour clamped at the border (so the last column has du = 0 and the
// top row dv = 0), stored in 16 bits as 0.5 + 0.5·d clamped to 0..1. A 2-component plane
// already holds (du, dv).
template <float (Source::*Field)(int, int) const>
void convert_uv(const Source& src, const ConvertOptions&, TypedImage& out) {
    const auto put = [&](int x, int y, int c, float d) {
        out.set_uint(x, y, c, quantize(0.5f + 0.5f * sanitize(d), kU16Max));
    };
    if (src.components() == 2) {
        for (int y = 0; y < src.height; ++y)
            for (int x = 0; x < src.width; ++x) {
                put(x, y, 0, src.at(x, y, 0));
                put(x, y, 1, src.at(x, y, 1));
            }
        return;
    }
    const auto f = [&](int x, int y) { return sanitize((src.*Field)(x, y)); };
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < src.width; ++x) {
            const float here = f(x, y);
            put(x, y, 0, f(std::min(x + 1, src.width - 1), y) - here);
            put(x, y, 1, f(x, std::min(y + 1, src.height - 1)) - here);
        }
}

void convert_bit(const Source& src, const ConvertOptions&, TypedImage& out) {
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < src.width; ++x)
            out.set_uint(x, y, 0, sanitize(src.alpha(x, y)) > 0.0f ? 1u : 0u);
}

/// How each semantic is converted and which plane component counts it can read.
struct Rule {
    Semantic semantic;
    std::array<bool, 5> reads;  // indexed by the plane's component count
    bool integer_plane;         // reads a uint32 plane (labels)
    ConvertFn convert;
};

constexpr std::array<bool, 5> kAny = {false, true, true, true, true};
constexpr std::array<bool, 5> kOne = {false, true, false, false, false};
constexpr std::array<bool, 5> kThree = {false, false, false, true, false};
constexpr std::array<bool, 5> kOneOrFour = {false, true, false, false, true};
constexpr std::array<bool, 5> kUv = {false, true, true, false, true};

constexpr std::array<Rule, 12> kRules = {{
    {Semantic::kColorAlpha, kAny, false, convert_color},
    {Semantic::kColor, kAny, false, convert_color},
    {Semantic::kRgbe, kAny, false, convert_rgbe},
    {Semantic::kAlpha, kOneOrFour, false, convert_alpha},
    {Semantic::kDepth, kOne, false, convert_copy},
    {Semantic::kNormal, kThree, false, convert_copy},
    {Semantic::kMotion, kThree, false, convert_copy},
    {Semantic::kLabel, kOne, true, convert_label},
    {Semantic::kUvAlpha, kUv, false, convert_uv<&Source::alpha>},
    {Semantic::kUvIntensity, kAny, false, convert_uv<&Source::intensity>},
    {Semantic::kBit, kOneOrFour, false, convert_bit},
    {Semantic::kCoverage, kOne, false, convert_copy},
}};

constexpr bool rules_in_order() {
    for (std::size_t i = 0; i < kRules.size(); ++i)
        if (static_cast<std::size_t>(kRules[i].semantic) != i) return false;
    return true;
}
static_assert(rules_in_order(), "kRules must be in Semantic order");

std::string plane_text(const Plane& plane) {
    std::string text = "a ";
    text += std::to_string(plane.components);
    text += plane.integer ? "-component integer plane of buffer " : "-component plane of buffer ";
    text += buffer_name(plane.buffer);
    return text;
}

// The inverse of the conversion, for to_plane().
float unit_value(const TypedImage& im, int x, int y, int c) {
    const ComponentType t = im.component();
    if (!is_integer(t)) return im.float_at(x, y, c);
    return static_cast<float>(im.uint_at(x, y, c)) / static_cast<float>(max_of(t));
}

}  // namespace

float sanitize(float v) {
    if (std::isnan(v)) return 0.0f;
    if (std::isinf(v)) return v > 0.0f ? kFloatMax : 0.0f;
    return v;
}

std::uint32_t quantize(float v, std::uint32_t max_value) {
    return quantize(v, max_value, 0.0f);
}

std::uint32_t quantize(float v, std::uint32_t max_value, float dither) {
    const float top = static_cast<float>(max_value);
    const float unit = std::clamp(sanitize(v), 0.0f, 1.0f);
    // Float arithmetic on purpose: it lands the float nearest to each half-step exactly on the
    // half-step, which then rounds up.
    const float rounded = std::floor(unit * top + 0.5f + dither);
    return static_cast<std::uint32_t>(std::clamp(rounded, 0.0f, top));
}

float dither_offset(int x, int y) {
    // Bayer index: interleave the bits of (x xor y) and y, lowest coordinate bits highest.
    const unsigned u = static_cast<unsigned>(x) & 15u;
    const unsigned v = static_cast<unsigned>(y) & 15u;
    const unsigned w = u ^ v;
    unsigned rank = 0;
    for (unsigned i = 0; i < 4; ++i) {
        const unsigned shift = 2u * (3u - i);
        rank |= (((w >> i) & 1u) << (shift + 1u)) | (((v >> i) & 1u) << shift);
    }
    return (static_cast<float>(rank) + 0.5f) / 256.0f - 0.5f;
}

void rgbe_encode(const float rgb[3], std::uint8_t out[4]) {
    float c[3];
    for (int i = 0; i < 3; ++i)
        c[i] = rgb[i] > 0.0f ? std::min(rgb[i], kFloatMax) : 0.0f;
    const float v = std::max({c[0], c[1], c[2]});
    if (v < 1e-32f) {
        out[0] = out[1] = out[2] = out[3] = 0;
        return;
    }
    int e = 0;
    const double f = std::frexp(static_cast<double>(v), &e);
    // The exponent byte e + 128 holds at most 255: larger values saturate at e = 127.
    const double scale = e <= 127 ? f * 256.0 / static_cast<double>(v) : std::ldexp(1.0, 8 - 127);
    e = std::min(e, 127);
    for (int i = 0; i < 3; ++i)
        out[i] = static_cast<std::uint8_t>(std::min(static_cast<double>(c[i]) * scale, 255.0));
    out[3] = static_cast<std::uint8_t>(e + 128);
}

void rgbe_decode(const std::uint8_t in[4], float rgb[3]) {
    if (in[3] == 0) {
        rgb[0] = rgb[1] = rgb[2] = 0.0f;
        return;
    }
    const double f = std::ldexp(1.0, static_cast<int>(in[3]) - 136);
    for (int i = 0; i < 3; ++i)
        rgb[i] = static_cast<float>((in[i] + 0.5) * f);
}

std::optional<TypedImage> convert(const Plane& source, int width, int height, DataTypeId type,
                                  const ConvertOptions& options, std::string& error) {
    const DataTypeDesc& desc = data_type(canonical_type(type));
    const Rule& rule = kRules[static_cast<std::size_t>(desc.semantic)];
    std::string type_text = "type \"";
    type_text += desc.name;
    type_text += '"';
    if (!(options.gamma > 0.0f) || !std::isfinite(options.gamma)) {
        error = "gamma must be a positive number, not " + std::to_string(options.gamma);
        return std::nullopt;
    }
    if (source.components < 1 || source.components > 4 || !rule.reads[source.components] ||
        source.integer != rule.integer_plane) {
        error = type_text;
        error += " cannot be converted from ";
        error += plane_text(source);
        return std::nullopt;
    }
    const auto values =
        checked_image_size(width, height, static_cast<std::size_t>(source.components));
    const auto out_bytes =
        checked_image_size(width, height,
                           static_cast<std::size_t>(desc.components) *
                               static_cast<std::size_t>(component_bytes(desc.component)));
    const std::size_t held = source.integer ? source.labels.size() : source.values.size();
    if (!values || !out_bytes || held != *values) {
        error = plane_text(source);
        error += " holds " + std::to_string(held) + " values, not " + std::to_string(width);
        error += " x " + std::to_string(height) + " x " + std::to_string(source.components);
        return std::nullopt;
    }
    TypedImage out;
    out.allocate(desc.id, width, height);
    rule.convert(Source{source, width, height}, options, out);
    return out;
}

std::optional<Plane> to_plane(const TypedImage& image, std::string& error) {
    const DataTypeDesc& desc = data_type(image.type);
    const auto bytes =
        checked_image_size(image.width, image.height,
                           static_cast<std::size_t>(desc.components) *
                               static_cast<std::size_t>(component_bytes(desc.component)));
    if (!bytes || *bytes != image.bytes.size()) {
        error = "image of type \"";
        error += desc.name;
        error += "\" holds " + std::to_string(image.bytes.size()) + " bytes, not the size of ";
        error += std::to_string(image.width) + " x " + std::to_string(image.height) + " pixels";
        return std::nullopt;
    }
    const bool color = desc.semantic == Semantic::kColorAlpha ||
                       desc.semantic == Semantic::kColor || desc.semantic == Semantic::kRgbe;
    const bool uv = desc.semantic == Semantic::kUvAlpha || desc.semantic == Semantic::kUvIntensity;
    Plane plane;
    plane.buffer = desc.buffer;
    plane.mode = buffer_kind(desc.buffer).default_mode;
    plane.components = color ? 4 : desc.components;
    plane.integer = desc.semantic == Semantic::kLabel;
    plane.precision = desc.precision;
    const std::size_t pixels =
        static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
    if (plane.integer) {
        plane.labels.resize(pixels);
        std::memcpy(plane.labels.data(), image.bytes.data(), pixels * sizeof(std::uint32_t));
        return plane;
    }
    plane.values.resize(pixels * static_cast<std::size_t>(plane.components));
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            float* out = plane.values.data() + plane.index(image.width, x, y);
            if (desc.semantic == Semantic::kRgbe) {
                std::uint8_t rgbe[4];
                for (int i = 0; i < 4; ++i)
                    rgbe[i] = static_cast<std::uint8_t>(image.uint_at(x, y, i));
                rgbe_decode(rgbe, out);
                out[3] = 1.0f;
                continue;
            }
            for (int c = 0; c < desc.components; ++c) {
                const float v = unit_value(image, x, y, c);
                out[c] = uv ? 2.0f * v - 1.0f : v;
            }
            if (color && desc.components == 3) out[3] = 1.0f;
        }
    return plane;
}

}  // namespace fbtrace::fb
