// Statistics of one image for fbinfo -p.
#include "tools/image_stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "framebuffers/convert.h"
#include "tools/image_kind.h"

namespace fbtrace::tools {
namespace {

using fb::Semantic;

bool is_colour(Semantic s) {
    return s == Semantic::kColorAlpha || s == Semantic::kColor || s == Semantic::kRgbe;
}

/// Range, mean and population deviation of a run of values (Welford's update, so that a
/// large mean does not swallow the deviation).
struct Accumulator {
    ChannelStats s;
    double mean = 0, m2 = 0;

    void add(double v) {
        if (s.finite == 0) s.min = s.max = v;
        s.min = std::min(s.min, v);
        s.max = std::max(s.max, v);
        ++s.finite;
        const double d = v - mean;
        mean += d / double(s.finite);
        m2 += d * (v - mean);
    }
    ChannelStats done() {
        s.mean = mean;
        s.stddev = s.finite ? std::sqrt(m2 / double(s.finite)) : 0.0;
        return s;
    }
};

/// Channel `c` of a float plane; NaN and infinities are counted, not accumulated.
ChannelStats float_channel(const fb::Plane& plane, std::size_t pixels, int c) {
    Accumulator a;
    for (std::size_t p = 0; p < pixels; ++p) {
        const float v = plane.values[p * static_cast<std::size_t>(plane.components) +
                                     static_cast<std::size_t>(c)];
        if (std::isnan(v))
            ++a.s.nan;
        else if (std::isinf(v))
            ++a.s.inf;
        else
            a.add(v);
    }
    return a.done();
}

ChannelStats label_channel(const fb::Plane& plane, std::size_t pixels) {
    Accumulator a;
    for (std::size_t p = 0; p < pixels; ++p)
        a.add(plane.labels[p]);
    return a.done();
}

Histogram luminance(const fb::Plane& plane, std::size_t pixels) {
    Histogram h;
    h.counts.assign(kHistogramBins, 0);
    std::vector<double> y(pixels);
    bool any = false;
    const auto n = static_cast<std::size_t>(plane.components);
    for (std::size_t p = 0; p < pixels; ++p) {
        const float* c = &plane.values[p * n];
        y[p] = fb::luma(c[0], c[1], c[2]);
        if (!std::isfinite(y[p])) continue;
        if (!any) h.lo = h.hi = y[p];
        any = true;
        h.lo = std::min(h.lo, y[p]);
        h.hi = std::max(h.hi, y[p]);
    }
    const double width = (h.hi - h.lo) / kHistogramBins;
    for (double v : y) {
        if (!std::isfinite(v)) {
            ++h.not_finite;
            continue;
        }
        // The top of the range goes into the last bin; a flat image fills the first.
        const int bin = width > 0 ? std::min(kHistogramBins - 1, int((v - h.lo) / width)) : 0;
        ++h.counts[static_cast<std::size_t>(bin)];
    }
    return h;
}

void label_counts(const fb::Plane& plane, std::size_t pixels, ImageStats& s) {
    std::unordered_map<std::uint32_t, std::size_t> counts;
    for (std::size_t p = 0; p < pixels; ++p) {
        if (plane.labels[p] == 0)
            ++s.label_no_hit;
        else
            ++counts[plane.labels[p]];
    }
    s.distinct_labels = counts.size();
    std::vector<LabelCount> all;
    all.reserve(counts.size());
    for (const auto& [label, n] : counts)
        all.push_back({label, n});
    std::sort(all.begin(), all.end(), [](const LabelCount& a, const LabelCount& b) {
        return a.pixels != b.pixels ? a.pixels > b.pixels : a.label < b.label;
    });
    if (all.size() > kTopLabels) all.resize(kTopLabels);
    s.top_labels = std::move(all);
}

void depth_counts(const fb::Plane& plane, std::size_t pixels, ImageStats& s) {
    for (std::size_t p = 0; p < pixels; ++p) {
        const float z = plane.values[p];
        if (z == 0) {
            ++s.depth_no_hit;
        } else if (!(z > 0) || std::isinf(z)) {
            ++s.depth_invalid;
        } else {
            if (s.depth_hits == 0) s.nearest_hit = s.farthest_hit = z;
            s.nearest_hit = std::min(s.nearest_hit, double(z));
            s.farthest_hit = std::max(s.farthest_hit, double(z));
            ++s.depth_hits;
        }
    }
}

void null_vectors(const fb::Plane& plane, std::size_t pixels, ImageStats& s) {
    for (std::size_t p = 0; p < pixels; ++p) {
        const float* v = &plane.values[p * 3];
        s.null_vectors += v[0] == 0 && v[1] == 0 && v[2] == 0;
    }
}

void append(std::string& out, const char* format, auto... args) {
    char line[256];
    std::snprintf(line, sizeof line, format, args...);
    out += line;
}

}  // namespace

std::optional<ImageStats> image_stats(const fb::TypedImage& image, std::string& error) {
    std::optional<fb::Plane> plane = fb::to_plane(image, error);
    if (!plane) return std::nullopt;
    ImageStats s;
    s.pixels = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
    const fb::ComponentType component = image.component();
    s.floating = component == fb::ComponentType::kHalf || component == fb::ComponentType::kFloat;
    const KindDesc& kind = kind_of(image.type);
    const std::vector<std::string_view> names = words(kind.values);
    const std::size_t needed = s.pixels * static_cast<std::size_t>(plane->components);
    if ((plane->integer ? plane->labels.size() : plane->values.size()) != needed ||
        names.size() > static_cast<std::size_t>(plane->components)) {
        error = "the image's storage does not match its size";
        return std::nullopt;
    }
    for (std::size_t c = 0; c < names.size(); ++c) {
        ChannelStats cs = plane->integer ? label_channel(*plane, s.pixels)
                                         : float_channel(*plane, s.pixels, static_cast<int>(c));
        cs.name = names[c];
        s.channels.push_back(std::move(cs));
    }
    const Semantic semantic = fb::data_type(image.type).semantic;
    if (is_colour(semantic)) s.luminance = luminance(*plane, s.pixels);
    if (semantic == Semantic::kLabel) label_counts(*plane, s.pixels, s);
    if (semantic == Semantic::kDepth) depth_counts(*plane, s.pixels, s);
    if (semantic == Semantic::kNormal || semantic == Semantic::kMotion)
        null_vectors(*plane, s.pixels, s);
    if (semantic == Semantic::kBit)
        for (std::size_t p = 0; p < s.pixels; ++p)
            s.bits_set += plane->values[p] != 0;
    return s;
}

std::string format_stats(const fb::TypedImage& image, const ImageStats& s,
                         const std::string& indent) {
    std::string out;
    const char* in = indent.c_str();
    append(out, "%s%-9s %14s %14s %14s %14s", in, "channel", "min", "max", "mean", "stddev");
    if (s.floating) append(out, " %8s %8s", "NaN", "Inf");
    out += '\n';
    for (const ChannelStats& c : s.channels) {
        append(out, "%s%-9s %14.6g %14.6g %14.6g %14.6g", in, c.name.c_str(), c.min, c.max, c.mean,
               c.stddev);
        if (s.floating) append(out, " %8zu %8zu", c.nan, c.inf);
        out += '\n';
    }
    const Semantic semantic = fb::data_type(image.type).semantic;
    if (semantic == Semantic::kDepth)
        append(out, "%shits %zu (depth %.6g .. %.6g), no hit (z = 0) %zu, invalid %zu\n", in,
               s.depth_hits, s.nearest_hit, s.farthest_hit, s.depth_no_hit, s.depth_invalid);
    if (semantic == Semantic::kNormal || semantic == Semantic::kMotion)
        append(out, "%snull vectors %zu of %zu\n", in, s.null_vectors, s.pixels);
    if (semantic == Semantic::kBit) append(out, "%sset %zu of %zu\n", in, s.bits_set, s.pixels);
    if (semantic == Semantic::kLabel) {
        append(out, "%sdistinct labels %zu, no hit (0) %zu\n", in, s.distinct_labels,
               s.label_no_hit);
        for (const LabelCount& l : s.top_labels)
            append(out, "%s  label %10u %10zu pixels\n", in, l.label, l.pixels);
    }
    if (s.luminance) {
        const Histogram& h = *s.luminance;
        append(out, "%sluminance (Rec.709) histogram, %d bins over %.6g .. %.6g", in,
               kHistogramBins, h.lo, h.hi);
        if (h.not_finite) append(out, ", %zu not finite", h.not_finite);
        out += ":\n";
        const std::size_t most = *std::max_element(h.counts.begin(), h.counts.end());
        const double width = (h.hi - h.lo) / kHistogramBins;
        constexpr int kBar = 40;
        for (std::size_t b = 0; b < h.counts.size(); ++b) {
            const int bar = most ? int((h.counts[b] * kBar + most - 1) / most) : 0;
            append(out, "%s  %12.6g %10zu ", in, h.lo + width * double(b), h.counts[b]);
            out.append(static_cast<std::size_t>(bar), '#');
            out += '\n';
        }
    }
    return out;
}

}  // namespace fbtrace::tools
