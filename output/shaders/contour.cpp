// contour: lines where the label changes between neighbouring pixels, or the normals turn by
// more than `normal_angle` degrees, composited over colour with the `color` (premultiplied
// "over"); `width` thickens them.
#include <algorithm>
#include <cmath>

#include "output/shaders/builtin.h"
#include "output/shaders/shader_util.h"

namespace fbtrace::output {

int32_t run_contour(const FbHost* host, FbImages* images, const FbParams* params) {
    const FbParam& color = shader::param(params, "color");
    const double angle = shader::number(params, "normal_angle");
    const int width = static_cast<int>(shader::number(params, "width"));
    if (width < 1 || width > 64) return shader::fail(host, "width must lie in [1, 64]");
    const FbImage* tag = shader::need(images, FB_BUFFER_TAG, 0);
    const FbImage* n = shader::need(images, FB_BUFFER_N, 0);
    if (!tag || !n) return shader::fail(host, "needs the tag and n buffers");
    const double cos_limit = std::cos(angle * 3.14159265358979323846 / 180.0);
    const int w = tag->width, h = tag->height;
    std::vector<std::uint8_t> edge(static_cast<std::size_t>(w) * h, 0);
    auto differs = [&](int x0, int y0, int x1, int y1) {
        if (*fb_pixel_u(tag, x0, y0) != *fb_pixel_u(tag, x1, y1)) return true;
        const float* a = fb_pixel_f(n, x0, y0);
        const float* b = fb_pixel_f(n, x1, y1);
        const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        const double lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        if (la == 0 || lb == 0) return false;  // no hit on either side: labels decide
        return (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (la * lb) < cos_limit;
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if ((x + 1 < w && differs(x, y, x + 1, y)) || (y + 1 < h && differs(x, y, x, y + 1)))
                for (int ey = y; ey < std::min(h, y + width); ++ey)
                    for (int ex = x; ex < std::min(w, x + width); ++ex)
                        edge[static_cast<std::size_t>(ey) * w + ex] = 1;
    const float a = static_cast<float>(color.values[3]);
    for (FbImage* im : shader::colour_targets(images))
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                if (!edge[static_cast<std::size_t>(y) * w + x]) continue;
                float* p = fb_pixel_f(im, x, y);
                for (int c = 0; c < 3; ++c)
                    p[c] = static_cast<float>(color.values[c]) * a + p[c] * (1 - a);
                p[3] = a + p[3] * (1 - a);
            }
    return FB_STATUS_OK;
}

}  // namespace fbtrace::output
