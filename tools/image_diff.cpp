// Channel-by-channel comparison of two decoded images and their difference picture.
#include "tools/image_diff.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "framebuffers/convert.h"

namespace fbtrace::tools {
namespace {

/// Both images as planes of one size and kind, or a reason why they cannot be compared.
struct PlanePair {
    fb::Plane a, b;
    std::size_t pixels = 0;
};

/// Nullopt with `error` if a plane cannot be made; `why` set if they do not match.
std::optional<PlanePair> planes_of(const fb::TypedImage& a, const fb::TypedImage& b,
                                   std::string& why, std::string& error) {
    auto pa = fb::to_plane(a, error);
    if (!pa) return std::nullopt;
    auto pb = fb::to_plane(b, error);
    if (!pb) return std::nullopt;
    if (a.width != b.width || a.height != b.height) {
        why = "sizes differ: " + std::to_string(a.width) + "x" + std::to_string(a.height) +
              " and " + std::to_string(b.width) + "x" + std::to_string(b.height);
    } else if (pa->components != pb->components || pa->integer != pb->integer) {
        why = "kinds differ: " + std::to_string(pa->components) + (pa->integer ? " label" : "") +
              " and " + std::to_string(pb->components) + (pb->integer ? " label" : "") +
              " components";
    }
    PlanePair p{std::move(*pa), std::move(*pb),
                static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height)};
    return p;
}

/// |a − b| of value i: labels exactly, two NaNs equal, a NaN against a number infinite.
double value_diff(const PlanePair& p, std::size_t i) {
    if (p.a.integer)
        return p.a.labels[i] == p.b.labels[i] ? 0.0
                                              : std::fabs(double(p.a.labels[i]) - p.b.labels[i]);
    const double x = p.a.values[i], y = p.b.values[i];
    if ((std::isnan(x) && std::isnan(y)) || x == y) return 0.0;
    const double d = std::fabs(x - y);
    return std::isnan(d) ? INFINITY : d;
}

char channel_name(int components, int c) {
    const char* names = components == 4   ? "RGBA"
                        : components == 3 ? "XYZ"
                        : components == 2 ? "UV"
                                          : "V";
    return names[c];
}

}  // namespace

bool ImageDiff::within() const {
    return comparable && std::all_of(channels.begin(), channels.end(),
                                     [](const ChannelDiff& c) { return c.over == 0; });
}

double ImageDiff::max_abs() const {
    double m = 0;
    for (const ChannelDiff& c : channels)
        m = std::max(m, c.max_abs);
    return m;
}

std::optional<ImageDiff> diff_images(const fb::TypedImage& a, const fb::TypedImage& b,
                                     double threshold, std::string& error) {
    ImageDiff diff;
    auto p = planes_of(a, b, diff.why, error);
    if (!p) return std::nullopt;
    if (!diff.why.empty()) return diff;
    diff.comparable = true;
    const int n = p->a.components;
    for (int c = 0; c < n; ++c) {
        ChannelDiff ch;
        ch.name = channel_name(n, c);
        double sum = 0;
        for (std::size_t px = 0; px < p->pixels; ++px) {
            const double d =
                value_diff(*p, px * static_cast<std::size_t>(n) + static_cast<std::size_t>(c));
            ch.max_abs = std::max(ch.max_abs, d);
            sum += std::isinf(d) ? 0 : d * d;
            ch.over += d > threshold;
        }
        ch.rmse = p->pixels ? std::sqrt(sum / double(p->pixels)) : 0.0;
        diff.channels.push_back(ch);
    }
    return diff;
}

std::string format_diff(const ImageDiff& diff) {
    if (!diff.comparable) return diff.why + "\n";
    char line[128];
    std::snprintf(line, sizeof line, "%-8s %14s %14s %10s %12s\n", "channel", "max |diff|", "RMSE",
                  "PSNR dB", "over thresh");
    std::string s = line;
    for (const ChannelDiff& c : diff.channels) {
        char psnr[32];
        if (c.rmse == 0)
            std::snprintf(psnr, sizeof psnr, "inf");
        else
            std::snprintf(psnr, sizeof psnr, "%.2f", 20 * std::log10(1.0 / c.rmse));
        std::snprintf(line, sizeof line, "%-8c %14.6g %14.6g %10s %12zu\n", c.name, c.max_abs,
                      c.rmse, psnr, c.over);
        s += line;
    }
    return s;
}

std::optional<fb::TypedImage> difference_image(const fb::TypedImage& a, const fb::TypedImage& b,
                                               std::string& error) {
    std::string why;
    auto p = planes_of(a, b, why, error);
    if (!p) return std::nullopt;
    if (!why.empty()) {
        error = why;
        return std::nullopt;
    }
    const std::size_t n = static_cast<std::size_t>(p->a.components);
    std::vector<double> per_pixel(p->pixels, 0.0);
    double largest = 0;
    for (std::size_t px = 0; px < p->pixels; ++px) {
        for (std::size_t c = 0; c < n; ++c)
            per_pixel[px] = std::max(per_pixel[px], value_diff(*p, px * n + c));
        if (std::isfinite(per_pixel[px])) largest = std::max(largest, per_pixel[px]);
    }
    fb::TypedImage out;
    out.allocate(fb::DataTypeId::kRgb, a.width, a.height);
    for (std::size_t px = 0; px < p->pixels; ++px) {
        const double d = per_pixel[px];
        std::uint8_t v = 0;
        if (d > 0) {
            // Labels and infinities show white; other differences scale to the largest one.
            const double t = p->a.integer || !std::isfinite(d) || largest == 0 ? 1.0 : d / largest;
            v = static_cast<std::uint8_t>(std::lround(64.0 + 191.0 * t));
        }
        for (std::size_t c = 0; c < 3; ++c)
            out.bytes[px * 3 + c] = v;
    }
    return out;
}

}  // namespace fbtrace::tools
