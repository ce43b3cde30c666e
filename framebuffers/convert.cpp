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

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "framebuffers/base/checked.h"
#include "framebuffers/half.h"

namespace fbtrace::fb {
namespace {

constexpr float kFloatMax = std::numeric_limits<float>::max();
// Pixels per parallel block of a conversion: enough to amortise a task, few enough that a
// 640x480 image still gives every core several blocks.
constexpr int kBlockPixels = 16384;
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

/// The rows [y0, y1) of the image that one call of a conversion fills.
struct Rows {
    int y0;
    int y1;
};

/// Where a conversion stores values: the image's bytes and its layout, read once per call so
/// that storing a value needs no look-up of the data type.
struct Target {
    std::uint8_t* base;
    int width;
    int components;

    std::size_t index(int x, int y, int c) const {
        return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(x)) *
                   static_cast<std::size_t>(components) +
               static_cast<std::size_t>(c);
    }
};

/// Stores value `v` of component type T at value index `i`.
template <class T>
void store(const Target& t, std::size_t i, T v) {
    std::memcpy(t.base + i * sizeof(T), &v, sizeof(T));
}

/// Calls `body(put)`, where put(i, v) stores integer `v` at value index `i` of `out` in its
/// component type (kU8 and kBit: a byte; kU16: two bytes; kU32: four), as set_uint does. The
/// type is chosen here, once, so the loops in `body` store directly.
template <class Body>
void with_uint_store(TypedImage& out, Body&& body) {
    const Target t{out.bytes.data(), out.width, out.components()};
    switch (component_bytes(out.component())) {
        case 1:
            body([t](std::size_t i, std::uint32_t v) { t.base[i] = static_cast<std::uint8_t>(v); });
            return;
        case 2:
            body([t](std::size_t i, std::uint32_t v) {
                store(t, i, static_cast<std::uint16_t>(v));
            });
            return;
        default:
            body([t](std::size_t i, std::uint32_t v) { store(t, i, v); });
            return;
    }
}

/// The same for float values, as set_float stores them (kFloat as is, kHalf as half).
template <class Body>
void with_float_store(TypedImage& out, Body&& body) {
    const Target t{out.bytes.data(), out.width, out.components()};
    switch (out.component()) {
        case ComponentType::kFloat:
            body([t](std::size_t i, float v) { store(t, i, v); });
            return;
        case ComponentType::kHalf:
            body([t](std::size_t i, float v) { store(t, i, float_to_half(v)); });
            return;
        default:
            with_uint_store(out, [&](auto put) {
                body([put](std::size_t i, float v) { put(i, static_cast<std::uint32_t>(v)); });
            });
            return;
    }
}

using ConvertFn = void (*)(const Source&, const ConvertOptions&, TypedImage&, Rows);

// rgba, rgb (and their 16-bit, fp and half variants).
void convert_color(const Source& src, const ConvertOptions& options, TypedImage& out, Rows rows) {
    const int components = out.components();
    const std::size_t step = static_cast<std::size_t>(components);
    const std::size_t first = static_cast<std::size_t>(rows.y0) * src.width * step;
    if (is_integer(out.component())) {
        const std::uint32_t max = max_of(out.component());
        with_uint_store(out, [&](auto put) {
            std::size_t i = first;
            for (int y = rows.y0; y < rows.y1; ++y)
                for (int x = 0; x < src.width; ++x, i += step) {
                    const Rgba c = clipped(src.rgba(x, y), options);
                    // One offset for every channel keeps premultiplied colour <= alpha.
                    const float offset = options.dither ? dither_offset(x, y) : 0.0f;
                    put(i, quantize(gamma_encoded(c.r, options.gamma), max, offset));
                    put(i + 1, quantize(gamma_encoded(c.g, options.gamma), max, offset));
                    put(i + 2, quantize(gamma_encoded(c.b, options.gamma), max, offset));
                    if (components == 4) put(i + 3, quantize(c.a, max, offset));
                }
        });
        return;
    }
    with_float_store(out, [&](auto put) {
        std::size_t i = first;
        for (int y = rows.y0; y < rows.y1; ++y)
            for (int x = 0; x < src.width; ++x, i += step) {
                Rgba c = src.rgba(x, y);
                if (!options.premultiply) c = unpremultiplied(c);
                put(i, c.r);
                put(i + 1, c.g);
                put(i + 2, c.b);
                if (components == 4) put(i + 3, c.a);
            }
    });
}

void convert_rgbe(const Source& src, const ConvertOptions& options, TypedImage& out, Rows rows) {
    std::uint8_t* row = out.bytes.data() + static_cast<std::size_t>(rows.y0) * src.width * 4;
    for (int y = rows.y0; y < rows.y1; ++y)
        for (int x = 0; x < src.width; ++x, row += 4) {
            Rgba c = sanitized(src.rgba(x, y));
            if (!options.premultiply) c = unpremultiplied(c);
            const float rgb[3] = {c.r, c.g, c.b};
            rgbe_encode(rgb, row);
        }
}

void convert_alpha(const Source& src, const ConvertOptions& options, TypedImage& out, Rows rows) {
    const std::size_t first = static_cast<std::size_t>(rows.y0) * src.width;
    if (!is_integer(out.component())) {
        with_float_store(out, [&](auto put) {
            std::size_t i = first;
            for (int y = rows.y0; y < rows.y1; ++y)
                for (int x = 0; x < src.width; ++x, ++i)
                    put(i, src.alpha(x, y));
        });
        return;
    }
    const std::uint32_t max = max_of(out.component());
    with_uint_store(out, [&](auto put) {
        std::size_t i = first;
        for (int y = rows.y0; y < rows.y1; ++y)
            for (int x = 0; x < src.width; ++x, ++i) {
                const float offset = options.dither ? dither_offset(x, y) : 0.0f;
                // A 4-component plane gives the alpha an rgba file of this render would hold
                // (colorclip rgb may raise it to max(R,G,B)).
                const float a = src.components() == 4
                                    ? clipped(src.rgba(x, y), options).a
                                    : std::clamp(sanitize(src.alpha(x, y)), 0.0f, 1.0f);
                put(i, quantize(a, max, offset));
            }
    });
}

/// Copies rows [y0, y1) of `values`, plane storage of 4-byte values in the image's layout.
template <class Storage>
void copy_rows(const Storage& values, const Source& src, TypedImage& out, Rows rows) {
    constexpr std::size_t kSize = sizeof(typename Storage::value_type);
    const std::size_t row_values = static_cast<std::size_t>(src.width) * src.components();
    const std::size_t first = static_cast<std::size_t>(rows.y0) * row_values;
    const std::size_t count = static_cast<std::size_t>(rows.y1 - rows.y0) * row_values;
    std::memcpy(out.bytes.data() + first * kSize, values.data() + first, count * kSize);
}

// z, n, m, coverage: the plane's floats as they are (same layout as the typed image).
void convert_copy(const Source& src, const ConvertOptions&, TypedImage& out, Rows rows) {
    copy_rows(src.plane.values, src, out, rows);
}

// Cryptomatte ranks: the first r pairs of each pixel (the most coverage first) and, with
// rank_data, the first r ranks' values, which follow the plane's R pairs.
void convert_ranks(const Source& src, const ConvertOptions& options, TypedImage& out, Rows rows) {
    const std::size_t in_step = static_cast<std::size_t>(src.components());
    const std::size_t out_step = static_cast<std::size_t>(out.components());
    const std::size_t per_rank = options.rank_data ? 2 + kRankData : 2;
    const std::size_t plane_ranks = in_step / per_rank, ranks = out_step / per_rank;
    const std::size_t pairs = 2 * ranks;
    for (int y = rows.y0; y < rows.y1; ++y)
        for (int x = 0; x < src.width; ++x) {
            const std::size_t pixel = static_cast<std::size_t>(y) * src.width + x;
            float* to = reinterpret_cast<float*>(out.bytes.data()) + pixel * out_step;
            const float* from = src.plane.values.data() + pixel * in_step;
            std::memcpy(to, from, pairs * sizeof(float));
            if (options.rank_data)
                std::memcpy(to + pairs, from + 2 * plane_ranks, kRankData * ranks * sizeof(float));
        }
}

void convert_label(const Source& src, const ConvertOptions&, TypedImage& out, Rows rows) {
    // Integers end to end: uint32 plane to uint32 image, never through a float.
    copy_rows(src.plane.labels, src, out, rows);
}

// Our decision (SPEC.md §2 is silent on the mapping): the bump basis (du, dv) of a field f is
// the forward difference to the right neighbour and to the upward neighbour (row y + 1; row 0
// is the bottom), the neighbour clamped at the border (so the last column has du = 0 and the
// top row dv = 0), stored in 16 bits as 0.5 + 0.5·d clamped to 0..1. A 2-component plane
// already holds (du, dv). Row y reads the plane's row y + 1, never the image: rows convert
// apart.
template <float (Source::*Field)(int, int) const>
void convert_uv(const Source& src, const ConvertOptions&, TypedImage& out, Rows rows) {
    const Target t{out.bytes.data(), out.width, 2};
    const auto put = [&](int x, int y, int c, float d) {
        store(t, t.index(x, y, c),
              static_cast<std::uint16_t>(quantize(0.5f + 0.5f * sanitize(d), kU16Max)));
    };
    if (src.components() == 2) {
        for (int y = rows.y0; y < rows.y1; ++y)
            for (int x = 0; x < src.width; ++x) {
                put(x, y, 0, src.at(x, y, 0));
                put(x, y, 1, src.at(x, y, 1));
            }
        return;
    }
    const auto f = [&](int x, int y) { return sanitize((src.*Field)(x, y)); };
    for (int y = rows.y0; y < rows.y1; ++y)
        for (int x = 0; x < src.width; ++x) {
            const float here = f(x, y);
            put(x, y, 0, f(std::min(x + 1, src.width - 1), y) - here);
            put(x, y, 1, f(x, std::min(y + 1, src.height - 1)) - here);
        }
}

void convert_bit(const Source& src, const ConvertOptions&, TypedImage& out, Rows rows) {
    std::uint8_t* bit = out.bytes.data() + static_cast<std::size_t>(rows.y0) * src.width;
    for (int y = rows.y0; y < rows.y1; ++y)
        for (int x = 0; x < src.width; ++x)
            *bit++ = sanitize(src.alpha(x, y)) > 0.0f ? 1u : 0u;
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

constexpr std::array<Rule, 14> kRules = {{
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
    {Semantic::kRanks, kAny, false, convert_ranks},  // any even count (convert_into checks)
    {Semantic::kDeep, kAny, false, convert_copy},    // the deep buffer's layout (ditto)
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
    TypedImage out;
    if (!convert_into(source, width, height, type, options, out, error)) return std::nullopt;
    return out;
}

bool convert_into(const Plane& source, int width, int height, DataTypeId type,
                  const ConvertOptions& options, TypedImage& out, std::string& error) {
    const DataTypeDesc& desc = data_type(canonical_type(type));
    const Rule& rule = kRules[static_cast<std::size_t>(desc.semantic)];
    std::string type_text = "type \"";
    type_text += desc.name;
    type_text += '"';
    if (!(options.gamma > 0.0f) || !std::isfinite(options.gamma)) {
        error = "gamma must be a positive number, not " + std::to_string(options.gamma);
        return false;
    }
    // Cryptomatte ranks copy a ranked plane of their own layer, however many pairs it holds.
    // Deep samples copy the deep buffer as it is.
    const bool ranks = desc.semantic == Semantic::kRanks;
    const bool deep = desc.semantic == Semantic::kDeep;
    const bool readable =
        ranks ? source.buffer == desc.buffer && source.components >= 2 &&
                    source.components % 2 == 0 && source.components <= 2 * kMaxRanks
        : deep ? source.buffer == desc.buffer && source.components == kDeepComponents
               : source.components >= 1 && source.components <= 4 && rule.reads[source.components];
    if (!readable || source.integer != rule.integer_plane) {
        error = type_text;
        error += " cannot be converted from ";
        error += plane_text(source);
        return false;
    }
    const auto values =
        checked_image_size(width, height, static_cast<std::size_t>(source.components));
    const int out_components =
        deep     ? source.components
        : !ranks ? desc.components
        : options.ranks > 0
            ? std::min(source.components, (options.rank_data ? 2 + kRankData : 2) * options.ranks)
            : source.components;
    const auto out_bytes =
        checked_image_size(width, height,
                           static_cast<std::size_t>(out_components) *
                               static_cast<std::size_t>(component_bytes(desc.component)));
    const std::size_t held = source.integer ? source.labels.size() : source.values.size();
    if (!values || !out_bytes || held != *values) {
        error = plane_text(source);
        error += " holds " + std::to_string(held) + " values, not " + std::to_string(width);
        error += " x " + std::to_string(height) + " x " + std::to_string(source.components);
        return false;
    }
    // Sized, not zero-filled: every conversion writes every byte, and storage that `out`
    // already had is reused as it stands.
    out.type = desc.id;
    out.width = width;
    out.height = height;
    out.own_components = ranks || deep ? out_components : 0;
    out.bytes.resize(*out_bytes);
    const Source src{source, width, height};
    // Row blocks in parallel: every row's values depend on the plane alone, so any split gives
    // the same bytes. Isolated, so that a thread waiting here for the blocks runs no unrelated
    // task (the executor's statements wait on each other's conversions).
    const int block_rows = std::max(1, kBlockPixels / std::max(1, width));
    tbb::this_task_arena::isolate([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, height, block_rows),
                          [&](const tbb::blocked_range<int>& r) {
                              rule.convert(src, options, out, {r.begin(), r.end()});
                          });
    });
    return true;
}

std::optional<Plane> to_plane(const TypedImage& image, std::string& error) {
    const DataTypeDesc& desc = data_type(image.type);
    const int components = image.components();
    const auto bytes =
        checked_image_size(image.width, image.height,
                           static_cast<std::size_t>(components) *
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
    plane.components = color ? 4 : components;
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
            for (int c = 0; c < components; ++c) {
                const float v = unit_value(image, x, y, c);
                out[c] = uv ? 2.0f * v - 1.0f : v;
            }
            if (color && desc.components == 3) out[3] = 1.0f;
        }
    return plane;
}

}  // namespace fbtrace::fb
