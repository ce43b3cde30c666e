// fbdiff: compares two images channel by channel (after mental ray's imf_diff):
// fbdiff A B [--threshold T]. Values are compared as the files mean them (8- and 16-bit as
// 0..1, floats as they are, labels exactly). Exit 0 if no difference exceeds T (default 0),
// 1 if one does or the images differ in size or kind, 2 on errors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "framebuffers/convert.h"
#include "tools/image_io.h"

int main(int argc, char** argv) {
    using namespace fbtrace;
    std::vector<std::string> files;
    double threshold = 0;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--threshold" && i + 1 < argc) {
            char* end = nullptr;
            threshold = std::strtod(argv[++i], &end);
            if (*end || !(threshold >= 0)) {
                std::fprintf(stderr, "fbdiff: error: --threshold needs a number >= 0\n");
                return 2;
            }
        } else if (a == "--help" || a == "-h") {
            std::printf("usage: fbdiff A B [--threshold T]\n");
            return 0;
        } else {
            files.push_back(a);
        }
    }
    if (files.size() != 2) {
        std::fprintf(stderr, "usage: fbdiff A B [--threshold T]\n");
        return 2;
    }
    std::string error;
    std::optional<fb::Plane> planes[2];
    int w[2], h[2];
    for (int k = 0; k < 2; ++k) {
        auto im = tools::load_image(files[static_cast<std::size_t>(k)], error);
        if (im) planes[k] = fb::to_plane(im->image, error);
        if (!im || !planes[k]) {
            std::fprintf(stderr, "fbdiff: error: %s\n", error.c_str());
            return 2;
        }
        w[k] = im->image.width;
        h[k] = im->image.height;
    }
    const fb::Plane& a = *planes[0];
    const fb::Plane& b = *planes[1];
    if (w[0] != w[1] || h[0] != h[1]) {
        std::printf("sizes differ: %dx%d and %dx%d\n", w[0], h[0], w[1], h[1]);
        return 1;
    }
    if (a.components != b.components || a.integer != b.integer) {
        std::printf("kinds differ: %d%s and %d%s components\n", a.components,
                    a.integer ? " label" : "", b.components, b.integer ? " label" : "");
        return 1;
    }
    const std::size_t pixels = static_cast<std::size_t>(w[0]) * h[0];
    bool over = false;
    std::printf("%-8s %14s %14s %10s %12s\n", "channel", "max |diff|", "RMSE", "PSNR dB",
                "over thresh");
    for (int c = 0; c < a.components; ++c) {
        double max = 0, sum = 0;
        std::size_t count = 0;
        for (std::size_t p = 0; p < pixels; ++p) {
            const std::size_t i =
                p * static_cast<std::size_t>(a.components) + static_cast<std::size_t>(c);
            double d;
            if (a.integer) {
                d = a.u[i] == b.u[i] ? 0.0 : std::fabs(double(a.u[i]) - double(b.u[i]));
            } else {
                const double x = a.f[i], y = b.f[i];
                d = (std::isnan(x) && std::isnan(y)) || x == y ? 0.0 : std::fabs(x - y);
                if (std::isnan(d)) d = INFINITY;  // NaN against a number differs
            }
            max = std::max(max, d);
            sum += std::isinf(d) ? 0 : d * d;
            count += d > threshold;
        }
        const double rmse = std::sqrt(sum / double(pixels));
        char psnr[32];
        if (rmse == 0)
            std::snprintf(psnr, sizeof psnr, "inf");
        else
            std::snprintf(psnr, sizeof psnr, "%.2f", 20 * std::log10(1.0 / rmse));
        const char* names = a.components == 4   ? "RGBA"
                            : a.components == 3 ? "XYZ"
                            : a.components == 2 ? "UV"
                                                : "V";
        std::printf("%-8c %14.6g %14.6g %10s %12zu\n", names[c], max, rmse, psnr, count);
        over = over || count > 0;
    }
    return over ? 1 : 0;
}
