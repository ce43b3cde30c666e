// motion_blur: a 2D ("2.5D", as mental ray's mip_motionblur calls it) scatter motion blur. Every
// moving pixel splats its colour along its raster motion (the world-space m buffer projected
// through the camera at its z) over `shutter` of the interval centred on its own time; a pixel
// receives a splat only where the moving surface lies in front of its own surface, so moving
// objects smear over what is behind them and never over static things in front of them.
#include <cmath>
#include <cstddef>
#include <vector>

#include "output/shaders/builtin.h"
#include "output/shaders/shader_util.h"

namespace fbtrace::output {
namespace {

// Raster motion of every pixel over the blurred part of the interval, in pixels.
struct Motion {
    std::vector<double> dx, dy;
    bool any = false;
};

Motion raster_motions(const FbCamera& cam, const FbImage& z, const FbImage& m, double shutter) {
    const std::size_t n = static_cast<std::size_t>(z.width) * z.height;
    Motion out{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
    for (int y = 0; y < z.height; ++y)
        for (int x = 0; x < z.width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * z.width + x;
            shader::raster_motion(cam, x, y, *fb_pixel_f(&z, x, y), fb_pixel_f(&m, x, y), out.dx[i],
                                  out.dy[i]);
            out.dx[i] *= shutter;
            out.dy[i] *= shutter;
            if (out.dx[i] != 0 || out.dy[i] != 0) out.any = true;
        }
    return out;
}

// Whether a surface at depth `front` covers one at depth `back` (0 = no hit, infinitely far).
// Equal depths count as in front, so a moving object blurs over itself.
bool in_front(float front, float back) {
    return front > 0 && (back <= 0 || front <= back);
}

}  // namespace

int32_t run_motion_blur(const FbHost* host, FbImages* images, const FbParams* params) {
    const double shutter = shader::number(params, "shutter");
    const int steps = static_cast<int>(shader::number(params, "steps"));
    if (!(shutter >= 0 && shutter <= 1)) return shader::fail(host, "shutter must lie in [0, 1]");
    if (steps < 2 || steps > 1024) return shader::fail(host, "steps must lie in [2, 1024]");
    const FbImage* z = shader::need(images, FB_BUFFER_Z, 0);
    const FbImage* m = shader::need(images, FB_BUFFER_M, 0);
    if (!z || !m) return shader::fail(host, "needs the z and m buffers");
    const int w = z->width, h = z->height;
    if (m->width != w || m->height != h)
        return shader::fail(host, "the z and m buffers differ in size");
    const std::vector<FbImage*> targets = shader::colour_targets(images);
    for (const FbImage* im : targets)
        if (im->width != w || im->height != h)
            return shader::fail(host, "a colour buffer differs in size from the z buffer");
    const Motion motion = raster_motions(*host->camera, *z, *m, shutter);
    // No motion anywhere: every pixel keeps its own colour, bit for bit.
    if (!motion.any) return FB_STATUS_OK;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    std::vector<float> depth(n);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            depth[static_cast<std::size_t>(y) * w + x] = *fb_pixel_f(z, x, y);
    for (FbImage* im : targets) {
        const std::vector<float> src = shader::copy_out(*im);
        // Received premultiplied colour and weight per pixel, summed in double in one fixed
        // order (sources in raster order, steps in order), so the result never depends on
        // threads or scheduling.
        std::vector<double> colour(n * 4, 0.0), weight(n, 0.0);
        const double share = 1.0 / steps;
        for (int y = 0; y < h; ++y) {
            if (host->should_abort(host->context)) return FB_STATUS_ABORTED;
            for (int x = 0; x < w; ++x) {
                const std::size_t s = static_cast<std::size_t>(y) * w + x;
                const double dx = motion.dx[s], dy = motion.dy[s];
                if (dx == 0 && dy == 0) continue;  // static pixels show through the remainder
                const float zs = depth[s];
                for (int k = 0; k < steps; ++k) {
                    // Positions from t = −0.5 to 0.5 of the motion: half of it each way, as
                    // mip_motionblur smears forward and backward. Bilinear splat: the four
                    // pixel centres around the position share the step's weight.
                    const double t = static_cast<double>(k) / (steps - 1) - 0.5;
                    const double fx = x + t * dx, fy = y + t * dy;
                    const double x0 = std::floor(fx), y0 = std::floor(fy);
                    const double tx = fx - x0, ty = fy - y0;
                    const double corner[4][3] = {{x0, y0, (1 - tx) * (1 - ty)},
                                                 {x0 + 1, y0, tx * (1 - ty)},
                                                 {x0, y0 + 1, (1 - tx) * ty},
                                                 {x0 + 1, y0 + 1, tx * ty}};
                    for (const auto& c : corner) {
                        if (c[2] == 0 || c[0] < 0 || c[1] < 0 || c[0] >= w || c[1] >= h) continue;
                        const std::size_t q =
                            static_cast<std::size_t>(c[1]) * w + static_cast<std::size_t>(c[0]);
                        if (!in_front(zs, depth[q])) continue;
                        const double wq = share * c[2];
                        weight[q] += wq;
                        for (int ch = 0; ch < 4; ++ch)
                            colour[q * 4 + ch] += wq * src[s * 4 + ch];
                    }
                }
            }
        }
        std::vector<float> out = src;
        for (std::size_t q = 0; q < n; ++q) {
            const double wq = weight[q];
            if (wq == 0) continue;
            for (int ch = 0; ch < 4; ++ch) {
                const double c = colour[q * 4 + ch];
                // Fully covered by moving front surfaces: their average. Partly covered: the
                // rest of the pixel still shows what it held. For a static pixel that is the
                // background; for a pixel of a moving object it is the object again, since a
                // single layer does not know what lies behind it.
                out[q * 4 + ch] =
                    static_cast<float>(wq >= 1 ? c / wq : c + (1 - wq) * double(src[q * 4 + ch]));
            }
        }
        shader::copy_in(*im, out);
    }
    return FB_STATUS_OK;
}

}  // namespace fbtrace::output
