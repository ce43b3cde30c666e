// motion_vectors (like mip_motion_vector): the world-space m buffer as raster-space pixel
// offsets (x right, y up) over the motion interval, scaled, optionally limited in length,
// written into the user buffers the statement names (2 or more float components).
#include <cmath>

#include "output/shaders/builtin.h"
#include "output/shaders/shader_util.h"

namespace fbtrace::output {

int32_t run_motion_vectors(const FbHost* host, FbImages* images, const FbParams* params) {
    const double scale = shader::number(params, "scale");
    const double max_length = shader::number(params, "max_displace");
    const FbImage* z = shader::need(images, FB_BUFFER_Z, 0);
    const FbImage* m = shader::need(images, FB_BUFFER_M, 0);
    if (!z || !m) return shader::fail(host, "needs the z and m buffers");
    int written = 0;
    for (int32_t t = 0; t < images->target_count; ++t) {
        FbImage* out = &images->images[images->targets[t]];
        if (out->kind < FB_BUFFER_USER0 || out->component != FB_COMPONENT_FLOAT32 ||
            out->components < 2)
            continue;
        for (int y = 0; y < out->height; ++y)
            for (int x = 0; x < out->width; ++x) {
                double dx, dy;
                shader::raster_motion(*host->camera, x, y, *fb_pixel_f(z, x, y),
                                      fb_pixel_f(m, x, y), dx, dy);
                dx *= scale;
                dy *= scale;
                const double len = std::sqrt(dx * dx + dy * dy);
                if (max_length > 0 && len > max_length) {
                    dx *= max_length / len;
                    dy *= max_length / len;
                }
                float* p = fb_pixel_f(out, x, y);
                p[0] = static_cast<float>(dx);
                p[1] = static_cast<float>(dy);
                for (int c = 2; c < out->components; ++c)
                    p[c] = c == 3 ? 1.0f : 0.0f;
            }
        ++written;
    }
    if (written == 0)
        return shader::fail(host,
                            "name a user buffer of 2 or more float components in the "
                            "statement's type list, e.g. output \"fb1\" \"motion_vectors\" ()");
    return FB_STATUS_OK;
}

}  // namespace fbtrace::output
