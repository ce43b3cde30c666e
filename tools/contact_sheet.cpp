// fbsheet's pictures and their layout.
#include "tools/contact_sheet.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>

#include "framebuffers/convert.h"
#include "tools/bitmap_font.h"

namespace fbtrace::tools {
namespace {

/// What the pictures of one image are scaled against, over the whole image.
struct Ranges {
    std::array<double, 4> lo{}, hi{};  // finite range of each channel
    double nearest = 0, farthest = 0;  // positive finite depths
    double longest = 0;                // the longest motion vector
    double longest_xy = 0;             // the longest vector of the first two channels
};

Ranges ranges_of(const fb::Plane& p, std::size_t pixels) {
    Ranges r;
    if (p.integer) return r;
    const auto n = static_cast<std::size_t>(p.components);
    std::array<bool, 4> seen{};
    bool hit = false;
    for (std::size_t i = 0; i < pixels; ++i) {
        const float* v = &p.values[i * n];
        for (std::size_t c = 0; c < std::min<std::size_t>(n, 4); ++c) {
            if (!std::isfinite(v[c])) continue;
            r.lo[c] = seen[c] ? std::min(r.lo[c], double(v[c])) : v[c];
            r.hi[c] = seen[c] ? std::max(r.hi[c], double(v[c])) : v[c];
            seen[c] = true;
        }
        if (v[0] > 0 && std::isfinite(v[0])) {
            r.nearest = hit ? std::min(r.nearest, double(v[0])) : v[0];
            r.farthest = hit ? std::max(r.farthest, double(v[0])) : v[0];
            hit = true;
        }
        if (n >= 2) {
            const double xy = std::hypot(double(v[0]), double(v[1]));
            if (std::isfinite(xy)) r.longest_xy = std::max(r.longest_xy, xy);
        }
        if (n >= 3) {
            const double len =
                std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
            if (std::isfinite(len)) r.longest = std::max(r.longest, len);
        }
    }
    return r;
}

std::uint8_t byte_of(double v) {
    if (!(v > 0)) return 0;  // also NaN
    if (v >= 1) return 255;
    return static_cast<std::uint8_t>(std::lround(v * 255.0));
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value clamped to 0..1.
double srgb(double linear) {
    const double v = std::clamp(linear, 0.0, 1.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

Rgb8 grey(double v) {
    const std::uint8_t b = byte_of(v);
    return {b, b, b};
}

/// h in turns (0..1), s and v in 0..1.
Rgb8 hsv(double h, double s, double v) {
    h = (h - std::floor(h)) * 6.0;
    const int sector = std::min(5, static_cast<int>(h));
    const double f = h - sector;
    const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    const std::array<std::array<double, 3>, 6> rgb = {
        {{v, t, p}, {q, v, p}, {p, v, t}, {p, q, v}, {t, p, v}, {v, p, q}}};
    const auto& c = rgb[static_cast<std::size_t>(sector)];
    return {byte_of(c[0]), byte_of(c[1]), byte_of(c[2])};
}

/// A pixel of the plane being drawn, with what the picture needs around it.
struct Pixel {
    const fb::Plane& plane;
    const Ranges& ranges;
    std::size_t index;  // pixel index in the plane
    int x, y;           // position in the picture (for the checkerboard)

    /// Channel `c`, or `fallback` if the plane has fewer channels.
    double value(int c, double fallback = 0) const {
        if (c >= plane.components) return fallback;
        return plane.values[index * static_cast<std::size_t>(plane.components) +
                            static_cast<std::size_t>(c)];
    }
};

// Premultiplied colour over a checkerboard of 8-pixel squares, clamped to 0..1, then
// sRGB-encoded; NaN counts as 0 and +Inf as 1 (fb::sanitize).
// Premultiplied colour over a checkerboard, clamped, sRGB.
Rgb8 over_checker(const Pixel& p, const std::array<double, 4>& rgba) {
    constexpr int kSquare = 8;
    const double checker = ((p.x / kSquare + p.y / kSquare) & 1) ? 0.30 : 0.12;
    const double a = std::clamp(double(fb::sanitize(float(rgba[3]))), 0.0, 1.0);
    std::array<std::uint8_t, 3> out{};
    for (int c = 0; c < 3; ++c) {
        const double v =
            std::clamp(double(fb::sanitize(float(rgba[static_cast<std::size_t>(c)]))), 0.0, 1.0);
        out[static_cast<std::size_t>(c)] = byte_of(srgb(v + (1 - a) * checker));
    }
    return {out[0], out[1], out[2]};
}

Rgb8 paint_colour(const Pixel& p) {
    return over_checker(p, {p.value(0), p.value(1), p.value(2), p.value(3, 1)});
}

// Deep samples flattened front to back (over), then drawn as colour.
Rgb8 paint_deep(const Pixel& p) {
    std::array<double, 4> flat{};
    const int n = std::clamp(static_cast<int>(p.value(0)), 0, fb::kDeepSurfaces);
    for (int k = 0; k < n; ++k) {
        const int r = 1 + k * fb::kDeepRecord;
        const double keep = 1 - flat[3];
        for (int c = 0; c < 4; ++c)
            flat[static_cast<std::size_t>(c)] += keep * p.value(r + c);
    }
    return over_checker(p, flat);
}

Rgb8 paint_grey(const Pixel& p) {
    return grey(fb::sanitize(float(p.value(0))));
}

// Near bright (255), far dark grey (48), so that the farthest hit stays distinct from black.
Rgb8 paint_depth(const Pixel& p) {
    const double z = p.value(0);
    if (z == 0) return kNoHitColour;
    if (!(z > 0) || std::isinf(z)) return kInvalidColour;
    const double span = p.ranges.farthest - p.ranges.nearest;
    const double t = span > 0 ? (z - p.ranges.nearest) / span : 0.0;
    return grey(1.0 - t * (1.0 - 48.0 / 255.0));
}

Rgb8 paint_normal(const Pixel& p) {
    if (p.value(0) == 0 && p.value(1) == 0 && p.value(2) == 0) return {};
    return {byte_of(p.value(0) * 0.5 + 0.5), byte_of(p.value(1) * 0.5 + 0.5),
            byte_of(p.value(2) * 0.5 + 0.5)};
}

// Hue: the direction in X and Y; value: the length relative to the longest vector; saturation:
// the share of the length that lies in X and Y (motion along Z alone is grey). Static: black.
Rgb8 paint_motion(const Pixel& p) {
    const double x = p.value(0), y = p.value(1), z = p.value(2);
    const double len = std::sqrt(x * x + y * y + z * z);
    if (!(len > 0) || !std::isfinite(len) || !(p.ranges.longest > 0)) return {};
    const double turns = std::atan2(y, x) / (2 * std::numbers::pi);
    return hsv(turns, std::sqrt(x * x + y * y) / len, len / p.ranges.longest);
}

// Hue: the direction of the first two channels (raster motion, x right, y up); value: their
// length relative to the longest.
Rgb8 paint_raster(const Pixel& p) {
    const double x = p.value(0), y = p.value(1);
    const double len = std::hypot(x, y);
    if (!(len > 0) || !std::isfinite(len) || !(p.ranges.longest_xy > 0)) return {};
    return hsv(std::atan2(y, x) / (2 * std::numbers::pi), 1.0, len / p.ranges.longest_xy);
}

Rgb8 paint_label(const Pixel& p) {
    return label_colour(p.plane.labels[p.index]);
}

Rgb8 paint_bit(const Pixel& p) {
    return p.value(0) != 0 ? Rgb8{255, 255, 255} : Rgb8{};
}

Rgb8 paint_uv(const Pixel& p) {
    return {byte_of(p.value(0) * 0.5 + 0.5), byte_of(p.value(1) * 0.5 + 0.5), 128};
}

// Each of the first three channels over its finite range; one channel is grey.
Rgb8 paint_range(const Pixel& p) {
    std::array<std::uint8_t, 3> out{};
    const int n = std::min(3, p.plane.components);
    for (int c = 0; c < n; ++c) {
        const auto k = static_cast<std::size_t>(c);
        const double span = p.ranges.hi[k] - p.ranges.lo[k];
        out[k] = byte_of(span > 0 ? (p.value(c) - p.ranges.lo[k]) / span : 0.0);
    }
    if (n == 1) out[1] = out[2] = out[0];
    return {out[0], out[1], out[2]};
}

// Cryptomatte: each rank's id coloured as a label of the id's bits, weighted by its coverage.
Rgb8 paint_cryptomatte(const Pixel& p) {
    double rgb[3] = {0, 0, 0};
    for (int c = 0; c + 1 < p.plane.components; c += 2) {
        const float id = static_cast<float>(p.value(c));
        const double coverage = p.value(c + 1);
        if (id == 0.0f || !(coverage > 0)) continue;
        const Rgb8 colour = label_colour(std::bit_cast<std::uint32_t>(id));
        rgb[0] += coverage * colour.r;
        rgb[1] += coverage * colour.g;
        rgb[2] += coverage * colour.b;
    }
    return {byte_of(rgb[0] / 255), byte_of(rgb[1] / 255), byte_of(rgb[2] / 255)};
}

// Cryptomatte: the coverage of the pixel's first rank, 0..1 grey.
Rgb8 paint_rank_coverage(const Pixel& p) {
    const std::uint8_t v = byte_of(p.value(1));
    return {v, v, v};
}

struct VisualDesc {
    Visual visual;
    Rgb8 (*paint)(const Pixel&);
    std::string_view legend;
};
constexpr std::array<VisualDesc, 13> kVisuals = {{
    {Visual::kColour, paint_colour, "clamped, sRGB"},
    {Visual::kGrey, paint_grey, "0..1 grey"},
    {Visual::kDepth, paint_depth, "near light, blue no hit"},
    {Visual::kNormal, paint_normal, "xyz*0.5+0.5"},
    {Visual::kMotion, paint_motion, "hue direction"},
    {Visual::kLabel, paint_label, "hashed colours"},
    {Visual::kBit, paint_bit, "black/white"},
    {Visual::kUv, paint_uv, "uv*0.5+0.5"},
    {Visual::kRange, paint_range, "stretched"},
    {Visual::kRaster, paint_raster, "hue direction (x y)"},
    {Visual::kCryptomatte, paint_cryptomatte, "id colours x coverage"},
    {Visual::kRankCoverage, paint_rank_coverage, "rank 0 coverage, grey"},
    {Visual::kDeep, paint_deep, "flattened, sRGB"},
}};

constexpr bool visuals_in_order() {
    for (std::size_t i = 0; i < kVisuals.size(); ++i)
        if (static_cast<std::size_t>(kVisuals[i].visual) != i) return false;
    return true;
}
static_assert(visuals_in_order(), "kVisuals must be in Visual order");

/// `text` cut to `width` pixels, ending in ".." when cut.
std::string fitted(const std::string& text, int width) {
    const auto chars = static_cast<std::size_t>(std::max(0, (width + 1) / kGlyphAdvance));
    if (text.size() <= chars) return text;
    if (chars < 3) return text.substr(0, chars);
    return text.substr(0, chars - 2) + "..";
}

void draw_text(Canvas& canvas, int x0, int y0, const std::string& text, Rgb8 colour) {
    for (std::size_t i = 0; i < text.size(); ++i)
        for (int gy = 0; gy < kGlyphHeight; ++gy)
            for (int gx = 0; gx < kGlyphWidth; ++gx) {
                const int x = x0 + static_cast<int>(i) * kGlyphAdvance + gx, y = y0 + gy;
                if (glyph_pixel(text[i], gx, gy) && x < canvas.width && y < canvas.height)
                    canvas.at(x, y) = colour;
            }
}

/// The picture height of a width × height image drawn `cell_width` wide.
int picture_height(const fb::TypedImage& image, int cell_width) {
    const double h = double(image.height) * cell_width / std::max(1, image.width);
    return static_cast<int>(std::clamp(std::lround(h), 1L, long(kMaxCellWidth) * 4));
}

}  // namespace

std::string_view legend(Visual visual) {
    return kVisuals[static_cast<std::size_t>(visual)].legend;
}

Canvas::Canvas(int w, int h, Rgb8 fill)
    : width(w),
      height(h),
      pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), fill) {}

Rgb8 label_colour(std::uint32_t label) {
    if (label == 0) return {};
    // An integer hash (xor-shift and multiply rounds) so that neighbouring labels differ.
    std::uint32_t h = label;
    h ^= h >> 16;
    h *= 0x7feb352dU;
    h ^= h >> 15;
    h *= 0x846ca68bU;
    h ^= h >> 16;
    const double hue = double(h & 0xffffU) / 65536.0;
    const double sat = 0.45 + 0.55 * double((h >> 16) & 0xffU) / 255.0;
    const double val = 0.6 + 0.4 * double(h >> 24) / 255.0;
    return hsv(hue, sat, val);
}

std::optional<Canvas> visualise(const fb::TypedImage& image, Visual visual, int width, int height,
                                std::string& error) {
    const std::optional<fb::Plane> plane = fb::to_plane(image, error);
    if (!plane) return std::nullopt;
    const std::size_t pixels =
        static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
    const std::size_t needed = pixels * static_cast<std::size_t>(plane->components);
    if (pixels == 0 || (plane->integer ? plane->labels.size() : plane->values.size()) != needed ||
        (visual == Visual::kLabel) != plane->integer) {
        error = "cannot be drawn as its type says";
        return std::nullopt;
    }
    const Ranges ranges = ranges_of(*plane, pixels);
    const auto paint = kVisuals[static_cast<std::size_t>(visual)].paint;
    Canvas out(width, height, kBackground);
    const auto w = static_cast<std::int64_t>(image.width),
               h = static_cast<std::int64_t>(image.height);
    for (int y = 0; y < height; ++y) {
        // The picture's row y (from the top) samples the image row nearest its centre.
        const std::int64_t from_top = std::min<std::int64_t>(h - 1, (2 * y + 1) * h / (2 * height));
        const std::int64_t row = h - 1 - from_top;
        for (int x = 0; x < width; ++x) {
            const std::int64_t col = std::min<std::int64_t>(w - 1, (2 * x + 1) * w / (2 * width));
            const Pixel p{*plane, ranges, static_cast<std::size_t>(row * w + col), x, y};
            out.at(x, y) = paint(p);
        }
    }
    return out;
}

std::optional<Canvas> make_sheet(const std::vector<SheetCell>& cells, const SheetOptions& options,
                                 std::string& error) {
    if (cells.empty()) {
        error = "no images";
        return std::nullopt;
    }
    const int n = static_cast<int>(cells.size());
    int columns = options.columns > 0 ? std::min(options.columns, n)
                                      : static_cast<int>(std::ceil(std::sqrt(double(n))));
    columns = std::max(1, columns);
    const int rows = (n + columns - 1) / columns;
    int cell_width = options.cell_width;
    if (cell_width <= 0) {
        int widest = 0;
        for (const SheetCell& c : cells)
            widest = std::max(widest, c.image->width);
        cell_width = std::clamp(widest, kMinCellWidth, kDefaultCellWidth);
    }
    std::vector<int> row_height(static_cast<std::size_t>(rows), 0);
    for (int i = 0; i < n; ++i) {
        int& rh = row_height[static_cast<std::size_t>(i / columns)];
        rh = std::max(rh, picture_height(*cells[static_cast<std::size_t>(i)].image, cell_width) +
                              kCaptionHeight);
    }
    std::int64_t total_height = kMargin;
    for (int rh : row_height)
        total_height += rh + kMargin;
    const std::int64_t total_width = std::int64_t(columns) * (cell_width + kMargin) + kMargin;
    constexpr std::int64_t kMaxPixels = std::int64_t(1) << 28;
    if (total_height > std::numeric_limits<int>::max() || total_width * total_height > kMaxPixels) {
        error = "the sheet would be larger than 2^28 pixels; use a smaller --size";
        return std::nullopt;
    }
    Canvas sheet(static_cast<int>(total_width), static_cast<int>(total_height), kBackground);
    int y0 = kMargin;
    for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < columns && r * columns + c < n; ++c) {
            const SheetCell& cell = cells[static_cast<std::size_t>(r * columns + c)];
            const int x0 = kMargin + c * (cell_width + kMargin);
            const int ph = picture_height(*cell.image, cell_width);
            const std::optional<Canvas> picture =
                visualise(*cell.image, cell.visual, cell_width, ph, error);
            if (!picture) {
                error = cell.title + ": " + error;
                return std::nullopt;
            }
            for (int y = 0; y < ph; ++y)
                for (int x = 0; x < cell_width; ++x)
                    sheet.at(x0 + x, y0 + y) = picture->at(x, y);
            draw_text(sheet, x0, y0 + ph + 3, fitted(cell.title, cell_width), {235, 235, 235});
            draw_text(sheet, x0, y0 + ph + 3 + kGlyphHeight + 2, fitted(cell.detail, cell_width),
                      {150, 150, 150});
        }
        y0 += row_height[static_cast<std::size_t>(r)] + kMargin;
    }
    return sheet;
}

fb::TypedImage to_image(const Canvas& canvas) {
    fb::TypedImage image;
    image.allocate(fb::DataTypeId::kRgb, canvas.width, canvas.height);
    for (int y = 0; y < canvas.height; ++y)
        for (int x = 0; x < canvas.width; ++x) {
            const Rgb8& p = canvas.at(x, y);
            std::uint8_t* out = &image.bytes[image.value_index(x, canvas.height - 1 - y, 0)];
            out[0] = p.r;
            out[1] = p.g;
            out[2] = p.b;
        }
    return image;
}

}  // namespace fbtrace::tools
