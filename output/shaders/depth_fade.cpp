// depth_fade (after mental ray's out_depthfade): fades colour to transparent between the
// depths tnear and tfar; a pixel without a hit (z = 0) is infinitely far, so fully faded.
#include <algorithm>

#include "output/shaders/builtin.h"
#include "output/shaders/shader_util.h"

namespace fbtrace::output {

int32_t run_depth_fade(const FbHost* host, FbImages* images, const FbParams* params) {
    const double tnear = shader::number(params, "tnear");
    const double tfar = shader::number(params, "tfar");
    if (!(tfar > tnear)) return shader::fail(host, "tfar must be greater than tnear");
    const FbImage* z = shader::need(images, FB_BUFFER_Z, 0);
    if (!z) return shader::fail(host, "needs the z buffer");
    for (FbImage* im : shader::colour_targets(images)) {
        for (int y = 0; y < im->height; ++y) {
            if (host->should_abort(host->context)) return FB_STATUS_ABORTED;
            for (int x = 0; x < im->width; ++x) {
                const float d = *fb_pixel_f(z, x, y);
                // Premultiplied colour: fading to transparent scales every channel.
                const double fade =
                    d <= 0.0f ? 1.0 : std::clamp((d - tnear) / (tfar - tnear), 0.0, 1.0);
                float* p = fb_pixel_f(im, x, y);
                for (int c = 0; c < 4; ++c)
                    p[c] = static_cast<float>(p[c] * (1.0 - fade));
            }
        }
    }
    return FB_STATUS_OK;
}

}  // namespace fbtrace::output
