// motion_blur: a 2D blur of colour along each pixel's motion, projected to raster space from
// the world-space m buffer (and z), over a fraction of the motion interval centred on the
// pixel's own time.
#include <algorithm>
#include <cmath>

#include "output/shaders/builtin.h"
#include "output/shaders/shader_util.h"

namespace fbtrace::output {

int32_t run_motion_blur(const FbHost* host, FbImages* images, const FbParams* params) {
    const double shutter = shader::number(params, "shutter");
    const int steps = static_cast<int>(shader::number(params, "steps"));
    if (!(shutter >= 0 && shutter <= 1)) return shader::fail(host, "shutter must lie in [0, 1]");
    if (steps < 2 || steps > 1024) return shader::fail(host, "steps must lie in [2, 1024]");
    const FbImage* z = shader::need(images, FB_BUFFER_Z, 0);
    const FbImage* m = shader::need(images, FB_BUFFER_M, 0);
    if (!z || !m) return shader::fail(host, "needs the z and m buffers");
    for (FbImage* im : shader::colour_targets(images)) {
        const int w = im->width, h = im->height;
        const std::vector<float> src = shader::copy_out(*im);
        std::vector<float> out = src;
        for (int y = 0; y < h; ++y) {
            if (host->should_abort(host->context)) return FB_STATUS_ABORTED;
            for (int x = 0; x < w; ++x) {
                double dx, dy;
                shader::raster_motion(*host->camera, x, y, *fb_pixel_f(z, x, y),
                                      fb_pixel_f(m, x, y), dx, dy);
                dx *= shutter;
                dy *= shutter;
                if (dx == 0 && dy == 0) continue;
                double sum[4] = {0, 0, 0, 0};
                for (int s = 0; s < steps; ++s) {
                    const double t = static_cast<double>(s) / (steps - 1) - 0.5;
                    for (int c = 0; c < 4; ++c)
                        sum[c] +=
                            shader::bilinear(src, w, h, 4, c, x + 0.5 + t * dx, y + 0.5 + t * dy);
                }
                for (int c = 0; c < 4; ++c)
                    out[(static_cast<std::size_t>(y) * w + x) * 4 + c] =
                        static_cast<float>(sum[c] / steps);
            }
        }
        shader::copy_in(*im, out);
    }
    return FB_STATUS_OK;
}

}  // namespace fbtrace::output
