// Plan building: which frame buffers the validated output statements need (SPEC.md §1).
#pragma once

#include <vector>

#include "framebuffers/plan.h"
#include "output/validate.h"

namespace fbtrace::output {

/// The plan `statements` need: each item's buffer in its mode at its type's precision (the
/// highest asked wins), shader statements' own declared buffers included; rgba always, in `+`
/// unless some statement names it; lighting only if something reads lit colour (rgba*, rgb*, rgbe,
/// vts, any shader statement, or a user buffer whose content is diffuse, specular or shadow; not
/// a* nor s*, its synonym).
fb::Plan build_plan(const std::vector<ResolvedStatement>& statements,
                    const fb::UserBufferDecls& user, fb::FilterDesc filter);

}  // namespace fbtrace::output
