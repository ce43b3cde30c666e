// exposure_gamma: colour times 2^exposure, then raised to 1/gamma, on unpremultiplied colour
// (alpha unchanged); pixels with alpha 0 are adjusted as they are.
#include <cmath>

#include "output/shaders/builtin.h"
#include "output/shaders/shader_util.h"

namespace fbtrace::output {

int32_t run_exposure_gamma(const FbHost* host, FbImages* images, const FbParams* params) {
    const double scale = std::exp2(shader::number(params, "exposure"));
    const double gamma = shader::number(params, "gamma");
    if (!(gamma > 0)) return shader::fail(host, "gamma must be positive");
    for (FbImage* im : shader::colour_targets(images))
        for (int y = 0; y < im->height; ++y)
            for (int x = 0; x < im->width; ++x) {
                float* p = fb_pixel_f(im, x, y);
                const double a = p[3] > 0 ? p[3] : 1.0;
                for (int c = 0; c < 3; ++c) {
                    const double v = p[c] / a * scale;
                    const double g = v > 0 ? std::pow(v, 1.0 / gamma) : v;
                    p[c] = static_cast<float>(g * a);
                }
            }
    return FB_STATUS_OK;
}

}  // namespace fbtrace::output
