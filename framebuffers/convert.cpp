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
        return plane.f[plane.index(width, x, y) + static_cast<std::size_t>(c)];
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
    const float m = max3(c);
    if (m <= limit) return c;
    const float s = desaturate ? limit / m : 1.0f;
    c.r = std::min(c.r * s, limit);
    c.g = std::min(c.g * s, limit);
    c.b = std::min(c.b * s, limit);
    return c;
}

/// The colour an integer type stores, before gamma: every channel ends in 0..1.
Rgba clipped(Rgba c, const ConvertOptions& o) {
    c = sanitized(c);
    switch (o.colorclip) {
        case ColorClip::kRgb:
            c = limit_rgb(c, 1.0f, o.desaturate);
            c.a = std::clamp(c.a, max3(c), 1.0f);
            break;
        case ColorClip::kAlpha:
            c.a = std::clamp(c.a, 0.0f, 1.0f);
            c = limit_rgb(c, c.a, o.desaturate);
            break;
        case ColorClip::kRaw:
            c = limit_rgb(c, 1.0f, o.desaturate);
            c.a = std::clamp(c.a, 0.0f, 1.0f);
            break;
    }
    // Clip in premultiplied space, where RGB <= A holds; dividing can still exceed 1 (raw).
    if (!o.premultiply) c = limit_rgb(unpremultiplied(c), 1.0f, o.desaturate);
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
        const float d = options.dither ? dither_offset(x, y) : 0.0f;
        out.set_uint(x, y, c, quantize(v, max, d));
    }
};

using ConvertFn = void (*)(const Source&, const ConvertOptions&, TypedImage&);

// rgba, rgb (and their 16-bit, fp and half variants).
void convert_color(const Source& src, const ConvertOptions& o, TypedImage& out) {
    const int n = out.components();
    if (is_integer(out.component())) {
        const IntegerWriter w{out, o};
        for (int y = 0; y < src.height; ++y)
            for (int x = 0; x < src.width; ++x) {
                const Rgba c = clipped(src.rgba(x, y), o);
                w.put(x, y, 0, gamma_encoded(c.r, o.gamma));
                w.put(x, y, 1, gamma_encoded(c.g, o.gamma));
                w.put(x, y, 2, gamma_encoded(c.b, o.gamma));
                if (n == 4) w.put(x, y, 3, c.a);
            }
        return;
    }
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < src.width; ++x) {
            Rgba c = src.rgba(x, y);
            if (!o.premultiply) c = unpremultiplied(c);
            out.set_float(x, y, 0, c.r);
            out.set_float(x, y, 1, c.g);
            out.set_float(x, y, 2, c.b);
            if (n == 4) out.set_float(x, y, 3, c.a);
        }
}

void convert_rgbe(const Source& src, const ConvertOptions& o, TypedImage& out) {
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < src.width; ++x) {
            Rgba c = sanitized(src.rgba(x, y));
            if (!o.premultiply) c = unpremultiplied(c);
            const float rgb[3] = {c.r, c.g, c.b};
            std::uint8_t e[4];
            rgbe_encode(rgb, e);
            for (int i = 0; i < 4; ++i)
                out.set_uint(x, y, i, e[i]);
        }
}

void convert_alpha(const Source& src, const ConvertOptions& o, TypedImage& out) {
    const bool integer = is_integer(out.component());
    const IntegerWriter w{out, o};
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < src.width; ++x) {
            if (!integer) {
                out.set_float(x, y, 0, src.alpha(x, y));
            } else if (src.components() == 4) {
                // The same alpha an rgba file of this render would hold (colorclip rgb may
                // raise it to max(R,G,B)).
                w.put(x, y, 0, clipped(src.rgba(x, y), o).a);
            } else {
                w.put(x, y, 0, std::clamp(sanitize(src.alpha(x, y)), 0.0f, 1.0f));
            }
        }
}

// z, n, m, coverage: the plane's floats as they are (same layout as the typed image).
void convert_copy(const Source& src, const ConvertOptions&, TypedImage& out) {
    std::memcpy(out.bytes.data(), src.plane.f.data(), src.plane.f.size() * sizeof(float));
}

void convert_label(const Source& src, const ConvertOptions&, TypedImage& out) {
    // Integers end to end: uint32 plane to uint32 image, never through a float.
    std::memcpy(out.bytes.data(), src.plane.u.data(), src.plane.u.size() * sizeof(std::uint32_t));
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

std::string plane_text(const Plane& p) {
    std::string s = "a ";
    s += std::to_string(p.components);
    s += p.integer ? "-component integer plane of buffer " : "-component plane of buffer ";
    s += buffer_name(p.buffer);
    return s;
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
    const float m = static_cast<float>(max_value);
    const float unit = std::clamp(sanitize(v), 0.0f, 1.0f);
    // Float arithmetic on purpose: it lands the float nearest to each half-step exactly on the
    // half-step, which then rounds up.
    const float r = std::floor(unit * m + 0.5f + dither);
    return static_cast<std::uint32_t>(std::clamp(r, 0.0f, m));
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
    const DataTypeDesc& d = data_type(canonical_type(type));
    const Rule& rule = kRules[static_cast<std::size_t>(d.semantic)];
    std::string type_text = "type \"";
    type_text += d.name;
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
                           static_cast<std::size_t>(d.components) *
                               static_cast<std::size_t>(component_bytes(d.component)));
    const std::size_t held = source.integer ? source.u.size() : source.f.size();
    if (!values || !out_bytes || held != *values) {
        error = plane_text(source);
        error += " holds " + std::to_string(held) + " values, not " + std::to_string(width);
        error += " x " + std::to_string(height) + " x " + std::to_string(source.components);
        return std::nullopt;
    }
    TypedImage out;
    out.allocate(d.id, width, height);
    rule.convert(Source{source, width, height}, options, out);
    return out;
}

std::optional<Plane> to_plane(const TypedImage& image, std::string& error) {
    const DataTypeDesc& d = data_type(image.type);
    const auto bytes =
        checked_image_size(image.width, image.height,
                           static_cast<std::size_t>(d.components) *
                               static_cast<std::size_t>(component_bytes(d.component)));
    if (!bytes || *bytes != image.bytes.size()) {
        error = "image of type \"";
        error += d.name;
        error += "\" holds " + std::to_string(image.bytes.size()) + " bytes, not the size of ";
        error += std::to_string(image.width) + " x " + std::to_string(image.height) + " pixels";
        return std::nullopt;
    }
    const bool color = d.semantic == Semantic::kColorAlpha || d.semantic == Semantic::kColor ||
                       d.semantic == Semantic::kRgbe;
    const bool uv = d.semantic == Semantic::kUvAlpha || d.semantic == Semantic::kUvIntensity;
    Plane p;
    p.buffer = d.buffer;
    p.mode = d.buffer == BufferId::kRgba ? Interp::kInterpolate : Interp::kLast;
    p.components = color ? 4 : d.components;
    p.integer = d.semantic == Semantic::kLabel;
    p.precision = d.precision;
    const std::size_t pixels =
        static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
    if (p.integer) {
        p.u.resize(pixels);
        std::memcpy(p.u.data(), image.bytes.data(), pixels * sizeof(std::uint32_t));
        return p;
    }
    p.f.resize(pixels * static_cast<std::size_t>(p.components));
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            float* out = p.f.data() + p.index(image.width, x, y);
            if (d.semantic == Semantic::kRgbe) {
                std::uint8_t e[4];
                for (int i = 0; i < 4; ++i)
                    e[i] = static_cast<std::uint8_t>(image.uint_at(x, y, i));
                rgbe_decode(e, out);
                out[3] = 1.0f;
                continue;
            }
            for (int c = 0; c < d.components; ++c) {
                const float v = unit_value(image, x, y, c);
                out[c] = uv ? 2.0f * v - 1.0f : v;
            }
            if (color && d.components == 3) out[3] = 1.0f;
        }
    return p;
}

}  // namespace fbtrace::fb
