/* depth_tint: an example output shader library written in plain C against
 * output/fbtrace_shader.h, built as its own shared library and loaded with `link`.
 *
 * Shader "depth_tint" (buffers "-z,-tag"): tints colour towards `color` with depth — no tint at
 * `near`, full tint at `far` and beyond, and where nothing was hit — and writes, into the first
 * float user buffer the statement names, the label (component 0) and the depth (component 1).
 *
 *   link "depth_tint.so"
 *   output "fb1" "depth_tint" ( "near" 2, "far" 8, "color" 0 0.3 1 )
 *
 * Build: cc -std=c99 -shared -fPIC -I<fbtrace>/output depth_tint.c -o depth_tint.so */
#include "fbtrace_shader.h"

#ifndef EXAMPLE_ABI_VERSION
#define EXAMPLE_ABI_VERSION FB_SHADER_ABI_VERSION
#endif

static int32_t run(const FbHost* host, FbImages* images, const FbParams* params) {
    const FbParam* near_p = fb_param(params, "near");
    const FbParam* far_p = fb_param(params, "far");
    const FbParam* color = fb_param(params, "color");
    FbImage* z = fb_find_image(images, FB_BUFFER_Z, 0);
    FbImage* tag = fb_find_image(images, FB_BUFFER_TAG, 0);
    FbImage* rgba = fb_find_image(images, FB_BUFFER_RGBA, 1);
    FbImage* out = NULL;
    int32_t i, x, y, c;
    double near_d, far_d;
    if (!near_p || !far_p || !color || !z || !tag || !rgba) {
        host->report(host->context, FB_SEVERITY_ERROR, "missing a parameter or a buffer");
        return FB_STATUS_ERROR;
    }
    near_d = near_p->values[0];
    far_d = far_p->values[0];
    if (!(far_d > near_d)) {
        host->report(host->context, FB_SEVERITY_ERROR, "far must be greater than near");
        return FB_STATUS_ERROR;
    }
    for (i = 0; i < images->target_count; ++i) {
        FbImage* im = &images->images[images->targets[i]];
        if (im->kind >= FB_BUFFER_USER0 && im->component == FB_COMPONENT_FLOAT32 &&
            im->components >= 2) {
            out = im;
            break;
        }
    }
    for (y = 0; y < rgba->height; ++y) {
        if (host->should_abort(host->context)) return FB_STATUS_ABORTED;
        for (x = 0; x < rgba->width; ++x) {
            const float d = *fb_pixel_f(z, x, y);
            double t = d <= 0.0f ? 1.0 : (d - near_d) / (far_d - near_d);
            float* p = fb_pixel_f(rgba, x, y);
            if (t < 0.0) t = 0.0;
            if (t > 1.0) t = 1.0;
            for (c = 0; c < 3; ++c)
                p[c] = (float)(p[c] * (1.0 - t) + color->values[c] * p[3] * t);
            if (out) {
                float* o = fb_pixel_f(out, x, y);
                o[0] = (float)*fb_pixel_u(tag, x, y);
                o[1] = d;
            }
        }
    }
    return FB_STATUS_OK;
}

static const FbParamDecl kParams[] = {
    {"near", FB_PARAM_SCALAR, {1}, 1, NULL, "depth without tint"},
    {"far", FB_PARAM_SCALAR, {10}, 1, NULL, "depth of full tint"},
    {"color", FB_PARAM_COLOR, {1, 0.5, 0, 1}, 4, NULL, "the tint"},
};

static const FbShaderDesc kShaders[] = {
    {"depth_tint", "-z,-tag", "tints colour with depth; label and depth into a user buffer", 3,
     kParams, run},
};

static const FbShaderLibrary kLibrary = {EXAMPLE_ABI_VERSION, "depth_tint example", 1, kShaders};

const FbShaderLibrary* fbtrace_shader_library(int32_t host_abi_version) {
    (void)host_abi_version; /* one table serves every host; the host checks the version */
    return &kLibrary;
}
