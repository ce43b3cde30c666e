// filter: a box or gaussian post-filter of the float buffers the statement names (colour by
// default). Box: (2r + 1)² taps for r = round(radius); gauss: standard deviation radius / 2
// over ±ceil(radius). Separable, clamped at the borders, summed in double.
#include <cmath>
#include <cstring>

#include "output/shaders/builtin.h"
#include "output/shaders/shader_util.h"

namespace fbtrace::output {

int32_t run_filter(const FbHost* host, FbImages* images, const FbParams* params) {
    const FbParam& kind = shader::param(params, "kind");
    const double radius = shader::number(params, "radius");
    const bool box = std::strcmp(kind.string, "box") == 0;
    if (!box && std::strcmp(kind.string, "gauss") != 0)
        return shader::fail(
            host, std::string("kind must be \"box\" or \"gauss\", found \"") + kind.string + "\"");
    if (!(radius >= 0) || radius > 256) return shader::fail(host, "radius must lie in [0, 256]");
    for (int32_t t = 0; t < images->target_count; ++t)
        if (images->images[images->targets[t]].component != FB_COMPONENT_FLOAT32)
            return shader::fail(host, "labels cannot be filtered");
    const int half =
        box ? static_cast<int>(std::lround(radius)) : static_cast<int>(std::ceil(radius));
    const std::vector<float> k =
        shader::kernel(half, box ? 0.0f : static_cast<float>(radius / 2.0));
    for (FbImage* im : shader::float_targets(images)) {
        std::vector<float> data = shader::copy_out(*im);
        shader::convolve(data, im->width, im->height, im->components, k);
        shader::copy_in(*im, data);
    }
    return FB_STATUS_OK;
}

}  // namespace fbtrace::output
