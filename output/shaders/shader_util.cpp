// Helpers the built-in output shaders share.
#include "output/shaders/shader_util.h"

#include <algorithm>

namespace fbtrace::output::shader {
namespace {

// Column-major 4×4 times a point.
void transform(const double m[16], const double p[3], double out[3]) {
    for (int r = 0; r < 3; ++r)
        out[r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r];
}

}  // namespace

int32_t fail(const FbHost* host, const std::string& message) {
    host->report(host->context, FB_SEVERITY_ERROR, message.c_str());
    return FB_STATUS_ERROR;
}

const FbParam& param(const FbParams* params, const char* name) {
    static const FbParam kMissing = {"", FB_PARAM_SCALAR, {0}, 0, ""};
    const FbParam* p = fb_param(params, name);
    return p ? *p : kMissing;
}

double number(const FbParams* params, const char* name) {
    return param(params, name).values[0];
}

FbImage* need(FbImages* images, int32_t kind, int32_t interpolate) {
    if (FbImage* im = fb_find_image(images, kind, interpolate)) return im;
    return fb_find_image(images, kind, -1);
}

std::vector<FbImage*> float_targets(FbImages* images) {
    std::vector<FbImage*> out;
    for (int32_t i = 0; i < images->target_count; ++i) {
        FbImage* im = &images->images[images->targets[i]];
        if (im->component == FB_COMPONENT_FLOAT32) out.push_back(im);
    }
    if (out.empty())
        if (FbImage* rgba = need(images, FB_BUFFER_RGBA, 1)) out.push_back(rgba);
    return out;
}

std::vector<FbImage*> colour_targets(FbImages* images) {
    std::vector<FbImage*> out;
    for (FbImage* im : float_targets(images))
        if (im->components == 4) out.push_back(im);
    if (out.empty())
        if (FbImage* rgba = need(images, FB_BUFFER_RGBA, 1)) out.push_back(rgba);
    return out;
}

void world_point(const FbCamera& c, double x, double y, double z, double out[3]) {
    const double fx = ((x - c.offset_x) / c.width - 0.5) * c.aperture;
    const double fy = ((y - c.offset_y) / c.height - 0.5) * c.aperture / c.aspect;
    const double p[3] = {c.orthographic ? fx : fx * z / c.focal,
                         c.orthographic ? fy : fy * z / c.focal, -z};
    transform(c.world_from_camera, p, out);
}

bool raster_point(const FbCamera& c, const double p[3], double& x, double& y) {
    double q[3];
    transform(c.camera_from_world, p, q);
    const double d = -q[2];
    double fx = q[0], fy = q[1];
    if (!c.orthographic) {
        if (!(d > 0)) return false;
        fx *= c.focal / d;
        fy *= c.focal / d;
    }
    x = (fx / c.aperture + 0.5) * c.width + c.offset_x;
    y = (fy * c.aspect / c.aperture + 0.5) * c.height + c.offset_y;
    return true;
}

void raster_motion(const FbCamera& c, int x, int y, float z, const float m[3], double& dx,
                   double& dy) {
    dx = dy = 0;
    if (z <= 0.0f || (m[0] == 0.0f && m[1] == 0.0f && m[2] == 0.0f)) return;
    const double rx = x + 0.5, ry = y + 0.5;
    double p[3];
    world_point(c, rx, ry, z, p);
    const double q[3] = {p[0] + m[0], p[1] + m[1], p[2] + m[2]};
    double qx, qy;
    if (!raster_point(c, q, qx, qy)) return;
    dx = qx - rx;
    dy = qy - ry;
}

std::vector<float> copy_out(const FbImage& im) {
    std::vector<float> out(static_cast<std::size_t>(im.width) * im.height * im.components);
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x) {
            const float* p = fb_pixel_f(&im, x, y);
            std::copy(p, p + im.components,
                      &out[(static_cast<std::size_t>(y) * im.width + x) * im.components]);
        }
    return out;
}

void copy_in(FbImage& im, const std::vector<float>& data) {
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x) {
            const float* s = &data[(static_cast<std::size_t>(y) * im.width + x) * im.components];
            std::copy(s, s + im.components, fb_pixel_f(&im, x, y));
        }
}

std::vector<float> kernel(int half, float sigma) {
    std::vector<float> k(static_cast<std::size_t>(2 * half + 1));
    double sum = 0;
    for (int i = -half; i <= half; ++i) {
        const double w = sigma > 0 ? std::exp(-0.5 * i * i / (double(sigma) * sigma)) : 1.0;
        k[static_cast<std::size_t>(i + half)] = static_cast<float>(w);
        sum += w;
    }
    for (float& w : k)
        w = static_cast<float>(w / sum);
    return k;
}

void convolve(std::vector<float>& data, int width, int height, int components,
              const std::vector<float>& k) {
    const int half = static_cast<int>(k.size() / 2);
    std::vector<float> tmp(data.size());
    auto index = [&](int x, int y, int c) {
        return (static_cast<std::size_t>(y) * width + x) * components + c;
    };
    // One 1D pass along x (dx = 1) or y (dy = 1), clamping at the borders.
    auto pass = [&](const std::vector<float>& src, std::vector<float>& dst, int dx, int dy) {
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x)
                for (int c = 0; c < components; ++c) {
                    double s = 0;
                    for (int i = -half; i <= half; ++i)
                        s += double(k[static_cast<std::size_t>(i + half)]) *
                             src[index(std::clamp(x + i * dx, 0, width - 1),
                                       std::clamp(y + i * dy, 0, height - 1), c)];
                    dst[index(x, y, c)] = static_cast<float>(s);
                }
    };
    pass(data, tmp, 1, 0);
    pass(tmp, data, 0, 1);
}

float bilinear(const std::vector<float>& data, int width, int height, int components, int c,
               double x, double y) {
    const double fx = std::clamp(x - 0.5, 0.0, double(width - 1));
    const double fy = std::clamp(y - 0.5, 0.0, double(height - 1));
    const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
    const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
    const double tx = fx - x0, ty = fy - y0;
    auto v = [&](int xx, int yy) {
        return double(data[(static_cast<std::size_t>(yy) * width + xx) * components + c]);
    };
    return static_cast<float>((1 - ty) * ((1 - tx) * v(x0, y0) + tx * v(x1, y0)) +
                              ty * ((1 - tx) * v(x0, y1) + tx * v(x1, y1)));
}

}  // namespace fbtrace::output::shader
