// label_matte: a matte of chosen objects — where the pixel's majority label (tag, with
// coverage planned) is one of `labels`, its coverage, else 0 (`invert` swaps) — written into
// every float buffer the statement names (rgba gets the matte in all four channels).
#include <algorithm>

#include "output/shaders/builtin.h"
#include "output/shaders/shader_util.h"

namespace fbtrace::output {

int32_t run_label_matte(const FbHost* host, FbImages* images, const FbParams* params) {
    const FbParam& labels = shader::param(params, "labels");
    const bool invert = shader::number(params, "invert") != 0;
    const FbImage* tag = shader::need(images, FB_BUFFER_TAG, 0);
    const FbImage* coverage = fb_find_image(images, FB_BUFFER_COVERAGE, -1);
    if (!tag || !coverage) return shader::fail(host, "needs the tag and coverage buffers");
    std::vector<FbImage*> targets;
    for (int32_t t = 0; t < images->target_count; ++t) {
        FbImage* im = &images->images[images->targets[t]];
        if (im->component == FB_COMPONENT_FLOAT32 && im->kind != FB_BUFFER_COVERAGE)
            targets.push_back(im);
    }
    if (targets.empty())
        return shader::fail(host,
                            "name the buffer to receive the matte in the statement's type "
                            "list, e.g. output \"fb2\" \"label_matte\" (\"labels\" [3])");
    for (int y = 0; y < tag->height; ++y)
        for (int x = 0; x < tag->width; ++x) {
            const std::uint32_t label = *fb_pixel_u(tag, x, y);
            bool chosen = false;
            for (int32_t i = 0; i < labels.count; ++i)
                if (label != 0 && static_cast<double>(label) == labels.values[i]) chosen = true;
            const float cov = *fb_pixel_f(coverage, x, y);
            const float matte = invert ? (chosen ? 1.0f - cov : 1.0f) : (chosen ? cov : 0.0f);
            for (FbImage* im : targets) {
                float* p = fb_pixel_f(im, x, y);
                std::fill(p, p + im->components, matte);
            }
        }
    return FB_STATUS_OK;
}

}  // namespace fbtrace::output
