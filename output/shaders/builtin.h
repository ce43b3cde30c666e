// The built-in output shaders: one library table, served through the same C ABI as the
// libraries a scene links.
#pragma once

#include "output/fbtrace_shader.h"

namespace fbtrace::output {

/// The built-in library (nullptr for another ABI version, as a linked library would).
const FbShaderLibrary* builtin_shader_library(int32_t host_abi_version);

// The shaders, one file each in output/shaders/.
int32_t run_depth_fade(const FbHost* host, FbImages* images, const FbParams* params);
int32_t run_glow(const FbHost* host, FbImages* images, const FbParams* params);
int32_t run_dof(const FbHost* host, FbImages* images, const FbParams* params);
int32_t run_motion_blur(const FbHost* host, FbImages* images, const FbParams* params);
int32_t run_motion_vectors(const FbHost* host, FbImages* images, const FbParams* params);
int32_t run_label_matte(const FbHost* host, FbImages* images, const FbParams* params);
int32_t run_contour(const FbHost* host, FbImages* images, const FbParams* params);
int32_t run_filter(const FbHost* host, FbImages* images, const FbParams* params);
int32_t run_exposure_gamma(const FbHost* host, FbImages* images, const FbParams* params);

}  // namespace fbtrace::output
