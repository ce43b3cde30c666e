// glow: a bright pass (colour above a threshold) blurred with a gaussian and added back,
// tinted; alpha grows with the light added so the glow shows over the background.
#include <algorithm>
#include <cmath>

#include "output/shaders/builtin.h"
#include "output/shaders/shader_util.h"

namespace fbtrace::output {

int32_t run_glow(const FbHost* host, FbImages* images, const FbParams* params) {
    const double threshold = shader::number(params, "threshold");
    const double radius = shader::number(params, "radius");
    const double intensity = shader::number(params, "intensity");
    const FbParam& tint = shader::param(params, "color");
    if (!(radius > 0) || radius > 256) return shader::fail(host, "radius must lie in (0, 256]");
    const int half = static_cast<int>(std::ceil(radius));
    const std::vector<float> k = shader::kernel(half, static_cast<float>(radius / 2.0));
    for (FbImage* im : shader::colour_targets(images)) {
        const int w = im->width, h = im->height;
        std::vector<float> bright(static_cast<std::size_t>(w) * h * 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const float* p = fb_pixel_f(im, x, y);
                for (int c = 0; c < 3; ++c)
                    bright[(static_cast<std::size_t>(y) * w + x) * 3 + c] =
                        static_cast<float>(std::max(0.0, p[c] - threshold));
            }
        if (host->should_abort(host->context)) return FB_STATUS_ABORTED;
        shader::convolve(bright, w, h, 3, k);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                float* p = fb_pixel_f(im, x, y);
                double added = 0;
                for (int c = 0; c < 3; ++c) {
                    const double g = intensity * tint.values[c] *
                                     bright[(static_cast<std::size_t>(y) * w + x) * 3 + c];
                    p[c] = static_cast<float>(p[c] + g);
                    added = std::max(added, g);
                }
                p[3] = static_cast<float>(std::min(1.0, p[3] + added));
            }
    }
    return FB_STATUS_OK;
}

}  // namespace fbtrace::output
