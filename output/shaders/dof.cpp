// dof: 2D depth of field from the z buffer. Each pixel's circle of confusion follows the thin
// lens: c = (f / N) · f · |z − z_f| / (z · (z_f − f)) on the film, in pixels through the
// camera's aperture; a pixel without a hit is infinitely far. Every pixel gathers the
// neighbours whose circles cover it (a scatter written as a gather), weighted by 1/area, so
// blurry foreground spreads over sharp background and not the other way round.
#include <algorithm>
#include <cmath>

#include "output/shaders/builtin.h"
#include "output/shaders/shader_util.h"

namespace fbtrace::output {

int32_t run_dof(const FbHost* host, FbImages* images, const FbParams* params) {
    const FbCamera& cam = *host->camera;
    const double focus = shader::number(params, "focus");
    const double fstop = shader::number(params, "fstop");
    double f = shader::number(params, "focal_length");
    if (f <= 0) f = cam.focal;
    const double max_coc = shader::number(params, "max_coc");
    if (cam.orthographic) return shader::fail(host, "needs a perspective camera");
    if (!(fstop > 0)) return shader::fail(host, "fstop must be positive");
    if (!(focus > f)) return shader::fail(host, "the focus distance must exceed the focal length");
    if (!(max_coc >= 1) || max_coc > 256) return shader::fail(host, "max_coc must lie in [1, 256]");
    const FbImage* z = shader::need(images, FB_BUFFER_Z, 0);
    if (!z) return shader::fail(host, "needs the z buffer");
    const double pixel = cam.aperture / cam.width;  // film units per pixel
    const int w = z->width, h = z->height;
    std::vector<float> radius(static_cast<std::size_t>(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double d = *fb_pixel_f(z, x, y);
            const double spread = d > 0 ? std::fabs(d - focus) / d : 1.0;  // no hit: d -> inf
            const double coc = (f / fstop) * f * spread / (focus - f) / pixel;
            radius[static_cast<std::size_t>(y) * w + x] =
                static_cast<float>(std::max(0.5, std::min(coc, max_coc) / 2.0));
        }
    const int reach = static_cast<int>(std::ceil(max_coc / 2.0));
    for (FbImage* im : shader::colour_targets(images)) {
        const std::vector<float> src = shader::copy_out(*im);
        std::vector<float> out(src.size());
        for (int y = 0; y < h; ++y) {
            if (host->should_abort(host->context)) return FB_STATUS_ABORTED;
            for (int x = 0; x < w; ++x) {
                double sum[4] = {0, 0, 0, 0}, wsum = 0;
                for (int qy = std::max(0, y - reach); qy <= std::min(h - 1, y + reach); ++qy)
                    for (int qx = std::max(0, x - reach); qx <= std::min(w - 1, x + reach); ++qx) {
                        const std::size_t q = static_cast<std::size_t>(qy) * w + qx;
                        const double r = radius[q];
                        const double dx = qx - x, dy = qy - y;
                        if (dx * dx + dy * dy > r * r) continue;
                        const double weight = 1.0 / (r * r);
                        for (int c = 0; c < 4; ++c)
                            sum[c] += weight * src[q * 4 + c];
                        wsum += weight;
                    }
                for (int c = 0; c < 4; ++c)
                    out[(static_cast<std::size_t>(y) * w + x) * 4 + c] =
                        static_cast<float>(sum[c] / wsum);
            }
        }
        shader::copy_in(*im, out);
    }
    return FB_STATUS_OK;
}

}  // namespace fbtrace::output
