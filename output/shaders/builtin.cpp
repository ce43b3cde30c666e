// The built-in output shaders' library table: the same C ABI a linked library serves.
#include "output/shaders/builtin.h"

#include <iterator>

namespace fbtrace::output {
namespace {

constexpr FbParamDecl kDepthFade[] = {
    {"tnear", FB_PARAM_SCALAR, {0}, 1, nullptr, "depth where fading starts"},
    {"tfar", FB_PARAM_SCALAR, {100}, 1, nullptr, "depth where colour is fully transparent"},
};
constexpr FbParamDecl kGlow[] = {
    {"threshold", FB_PARAM_SCALAR, {1}, 1, nullptr, "colour above this value glows"},
    {"radius", FB_PARAM_SCALAR, {8}, 1, nullptr, "blur radius in pixels (gaussian sigma radius/2)"},
    {"intensity", FB_PARAM_SCALAR, {1}, 1, nullptr, "how much of the blurred bright pass is added"},
    {"color", FB_PARAM_COLOR, {1, 1, 1, 1}, 4, nullptr, "tint of the glow"},
};
constexpr FbParamDecl kDof[] = {
    {"focus", FB_PARAM_SCALAR, {10}, 1, nullptr, "distance in focus (scene units)"},
    {"fstop", FB_PARAM_SCALAR, {5.6}, 1, nullptr, "lens f-number"},
    {"focal_length", FB_PARAM_SCALAR, {0}, 1, nullptr, "lens focal length; 0: the camera's focal"},
    {"max_coc",
     FB_PARAM_SCALAR,
     {16},
     1,
     nullptr,
     "largest circle of confusion, pixels (diameter)"},
};
constexpr FbParamDecl kMotionBlur[] = {
    {"shutter", FB_PARAM_SCALAR, {0.5}, 1, nullptr, "fraction of the motion interval blurred over"},
    {"steps", FB_PARAM_INTEGER, {16}, 1, nullptr, "splats along each moving pixel's motion"},
};
constexpr FbParamDecl kMotionVectors[] = {
    {"scale", FB_PARAM_SCALAR, {1}, 1, nullptr, "multiplies the pixel offsets"},
    {"max_displace", FB_PARAM_SCALAR, {0}, 1, nullptr, "longest offset in pixels; 0: unlimited"},
};
constexpr FbParamDecl kLabelMatte[] = {
    {"labels", FB_PARAM_INTEGER_ARRAY, {1}, 1, nullptr, "the labels (tags) in the matte"},
    {"invert", FB_PARAM_BOOLEAN, {0}, 1, nullptr, "matte everything but those labels"},
};
constexpr FbParamDecl kContour[] = {
    {"color", FB_PARAM_COLOR, {0, 0, 0, 1}, 4, nullptr, "line colour (alpha: opacity)"},
    {"normal_angle", FB_PARAM_SCALAR, {30}, 1, nullptr, "degrees between normals that make a line"},
    {"width", FB_PARAM_INTEGER, {1}, 1, nullptr, "line width in pixels"},
};
constexpr FbParamDecl kFilter[] = {
    {"kind", FB_PARAM_STRING, {0}, 0, "box", "\"box\" or \"gauss\""},
    {"radius", FB_PARAM_SCALAR, {1}, 1, nullptr, "box: half-width in pixels; gauss: 2 sigma"},
};
constexpr FbParamDecl kExposureGamma[] = {
    {"exposure", FB_PARAM_SCALAR, {0}, 1, nullptr, "stops: colour times 2^exposure"},
    {"gamma", FB_PARAM_SCALAR, {1}, 1, nullptr, "colour raised to 1/gamma"},
};

template <std::size_t N>
constexpr int32_t count(const FbParamDecl (&)[N]) {
    return static_cast<int32_t>(N);
}

const FbShaderDesc kShaders[] = {
    {"depth_fade", "+rgba,-z", "fade to transparent between tnear and tfar (out_depthfade)",
     count(kDepthFade), kDepthFade, run_depth_fade},
    {"glow", "+rgba", "bright pass, blurred and added back", count(kGlow), kGlow, run_glow},
    {"dof", "+rgba,-z", "2D depth of field from z (thin lens)", count(kDof), kDof, run_dof},
    {"motion_blur", "+rgba,-z,-m",
     "2D motion blur: moving surfaces smear over what lies behind them", count(kMotionBlur),
     kMotionBlur, run_motion_blur},
    {"motion_vectors", "-z,-m", "raster-space pixel offsets into the named user buffer",
     count(kMotionVectors), kMotionVectors, run_motion_vectors},
    {"label_matte", "-tag,coverage", "matte of chosen labels into the named buffer",
     count(kLabelMatte), kLabelMatte, run_label_matte},
    {"contour", "+rgba,-tag,-n", "lines where labels or normals change, over colour",
     count(kContour), kContour, run_contour},
    {"filter", "", "box or gauss post-filter of the named buffers (colour by default)",
     count(kFilter), kFilter, run_filter},
    {"exposure_gamma", "+rgba", "exposure and gamma on unpremultiplied colour",
     count(kExposureGamma), kExposureGamma, run_exposure_gamma},
};

const FbShaderLibrary kLibrary = {FB_SHADER_ABI_VERSION, "fbtrace built-in",
                                  static_cast<int32_t>(std::size(kShaders)), kShaders};

}  // namespace

const FbShaderLibrary* builtin_shader_library(int32_t host_abi_version) {
    return host_abi_version == FB_SHADER_ABI_VERSION ? &kLibrary : nullptr;
}

}  // namespace fbtrace::output
