// Statistics of one image for fbinfo -p (after mental ray's imf_info -p): per channel range,
// mean, deviation and non-finite counts, a luminance histogram of colour, label counts,
// depth hits, null vectors and set bits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "framebuffers/typed_image.h"

namespace fbtrace::tools {

/// One channel of the value plane (8- and 16-bit values as v/max, labels as integers).
struct ChannelStats {
    std::string name;
    std::size_t finite = 0;  // values that take part in min, max, mean, deviation
    std::size_t nan = 0;
    std::size_t inf = 0;
    double min = 0, max = 0, mean = 0, stddev = 0;  // population deviation
};

/// Rec.709 luminance of the colour as stored, in equal bins over its finite range.
struct Histogram {
    double lo = 0, hi = 0;
    std::vector<std::size_t> counts;
    std::size_t not_finite = 0;  // pixels whose luminance is NaN or infinite
};

/// A label and the pixels that carry it.
struct LabelCount {
    std::uint32_t label;
    std::size_t pixels;
};

/// What fbinfo -p prints about one image.
struct ImageStats {
    std::size_t pixels = 0;
    bool floating = false;  // half or float components: NaN and Inf can occur
    std::vector<ChannelStats> channels;
    std::optional<Histogram> luminance;  // colour types
    // Labels (tag): 0 is no hit; the others by pixel count, most frequent first.
    std::size_t label_no_hit = 0, distinct_labels = 0;
    std::vector<LabelCount> top_labels;
    // Depth (z): 0 is no hit; negative and non-finite depths are invalid.
    std::size_t depth_hits = 0, depth_no_hit = 0, depth_invalid = 0;
    double nearest_hit = 0, farthest_hit = 0;  // over the hits (0 if there are none)
    // Normals and motion: null vectors (no hit; for motion also static).
    std::size_t null_vectors = 0;
    // bit: pixels set.
    std::size_t bits_set = 0;
};

/// Bins of the luminance histogram.
inline constexpr int kHistogramBins = 16;
/// Labels listed as the most frequent.
inline constexpr std::size_t kTopLabels = 8;

/// The statistics of `image`; nullopt with `error` if its storage does not match its size.
std::optional<ImageStats> image_stats(const fb::TypedImage& image, std::string& error);

/// The statistics as fbinfo prints them, each line indented by `indent`.
std::string format_stats(const fb::TypedImage& image, const ImageStats& stats,
                         const std::string& indent);

}  // namespace fbtrace::tools
