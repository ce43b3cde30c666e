// Helpers the built-in output shaders share: buffer lookup, parameters, messages, the camera's
// raster projection and separable blurs.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "output/fbtrace_shader.h"

namespace fbtrace::output::shader {

/// Reports through the host; returns FB_STATUS_ERROR for `return fail(...)`.
int32_t fail(const FbHost* host, const std::string& message);

/// The parameter called `name` (the declaration guarantees it exists; an empty one if not).
const FbParam& param(const FbParams* params, const char* name);
/// The parameter's first number.
double number(const FbParams* params, const char* name);

/// The 4-component float buffers the statement's type list names (rgba, colour user buffers);
/// if it names none, the `+rgba` buffer (else any rgba buffer).
std::vector<FbImage*> colour_targets(FbImages* images);

/// The statement's float targets of any component count; if none, `+rgba`.
std::vector<FbImage*> float_targets(FbImages* images);

/// A buffer the shader declared: `kind` in mode `interpolate`, else in the other mode.
FbImage* need(FbImages* images, int32_t kind, int32_t interpolate);

/// World-space position of the surface seen at the centre of pixel (x, y) at depth z (> 0).
void world_point(const FbCamera& c, double x, double y, double z, double out[3]);
/// Raster position of a world point; false if it lies behind a perspective camera.
bool raster_point(const FbCamera& c, const double p[3], double& x, double& y);
/// Raster displacement over the whole motion interval of the surface at pixel (x, y) with depth
/// z and world motion m; (0, 0) where z is 0 or m is null.
void raster_motion(const FbCamera& c, int x, int y, float z, const float m[3], double& dx,
                   double& dy);

/// Copies an image's float pixels out (row 0 bottom), `components` per pixel, densely.
std::vector<float> copy_out(const FbImage& im);
/// Writes densely packed pixels back into the image.
void copy_in(FbImage& im, const std::vector<float>& data);

/// A normalised 1-D kernel: gaussian of standard deviation `sigma` over [-half, half], or a box
/// of 2·half + 1 taps when `sigma` <= 0.
std::vector<float> kernel(int half, float sigma);
/// Separable convolution of densely packed pixels with `k` horizontally then vertically,
/// clamping at the borders; sums in double, in a fixed order.
void convolve(std::vector<float>& data, int width, int height, int components,
              const std::vector<float>& k);

/// Bilinear fetch of component c at raster position (x, y) (pixel centres at i + 0.5),
/// clamped to the image.
float bilinear(const std::vector<float>& data, int width, int height, int components, int c,
               double x, double y);

}  // namespace fbtrace::output::shader
