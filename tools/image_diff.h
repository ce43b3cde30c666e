// Channel-by-channel comparison of two decoded images (fbdiff, the golden tests) and a
// difference picture that makes small differences visible.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "framebuffers/typed_image.h"

namespace fbtrace::tools {

/// The differences of one channel.
struct ChannelDiff {
    char name = 'V';       // R G B A, X Y Z, U V or V
    double max_abs = 0;    // largest |a − b| (infinite where a NaN meets a number)
    double rmse = 0;       // root mean square of the finite differences
    std::size_t over = 0;  // values whose difference exceeds the threshold
};

/// Two images compared. `comparable` is false, with `why`, if sizes or kinds differ.
struct ImageDiff {
    bool comparable = false;
    std::string why;
    std::vector<ChannelDiff> channels;

    /// True if the images are comparable and no value differs by more than the threshold.
    bool within() const;
    /// The largest difference over all channels.
    double max_abs() const;
};

/// Compares `a` and `b` as the files mean them (8- and 16-bit as 0..1, floats as they are,
/// labels exactly), counting values that differ by more than `threshold`. Nullopt with
/// `error` if an image cannot be read as values.
std::optional<ImageDiff> diff_images(const fb::TypedImage& a, const fb::TypedImage& b,
                                     double threshold, std::string& error);

/// The table fbdiff prints: one line per channel with max |diff|, RMSE, PSNR, over threshold.
std::string format_diff(const ImageDiff& diff);

/// An rgb picture of |a − b| (largest channel difference per pixel) scaled so that the
/// largest difference is white and every differing pixel is at least a quarter grey; labels
/// that differ are white. Nullopt with `error` if the images are not comparable.
std::optional<fb::TypedImage> difference_image(const fb::TypedImage& a, const fb::TypedImage& b,
                                               std::string& error);

}  // namespace fbtrace::tools
