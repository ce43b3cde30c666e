// The statements one frame runs: the camera's output statements, then its framebuffer blocks'
// files (SPEC.md §3).
#pragma once

#include <vector>

#include "framebuffers/base/diagnostics.h"
#include "framebuffers/plan.h"
#include "output/statement.h"
#include "renderer/scene_desc.h"

namespace fbtrace::render {

/// The statements of a frame in execution order: the camera's output statements, `= "named"`
/// shaders replaced by their definitions, with the framebuffer blocks that a shader's string
/// parameters name (`"frameBuffer" "mayaColor"`) added to its targets; then one file statement
/// per file the framebuffer blocks name (blocks naming one file write it together). `user`
/// gains the user frame buffers (fb0..fb7) that needed `user on` blocks take. Errors go to
/// `diags`, located at the block.
std::vector<output::OutputStatement> camera_statements(const SceneDesc& scene, const Camera& cam,
                                                       fb::UserBufferDecls& user,
                                                       Diagnostics& diags);

}  // namespace fbtrace::render
