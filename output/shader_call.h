// Shader statements resolved against the registry: the shader, the buffers it declares and
// every parameter checked and filled (SPEC.md §3).
#pragma once

#include <string>
#include <vector>

#include "framebuffers/base/diagnostics.h"
#include "framebuffers/plan.h"
#include "output/fbtrace_shader.h"
#include "output/shader_registry.h"
#include "output/statement.h"
#include "output/validate.h"

namespace fbtrace::output {

/// One shader statement ready to run. Not copyable: `params` point into `strings`.
struct ShaderCall {
    ShaderCall() = default;
    ShaderCall(const ShaderCall&) = delete;
    ShaderCall& operator=(const ShaderCall&) = delete;

    const ShaderEntry* shader = nullptr;
    std::vector<TypeItem> needs;       // the shader's declared buffers, parsed
    std::vector<std::string> strings;  // storage of string parameter values
    std::vector<FbParam> params;       // every declared parameter, in declaration order
};

/// Resolves every shader statement of `statements` against `registry`: parses the shader's
/// declared buffer list, checks each scene parameter against the declaration (unknown names
/// and wrong types are errors listing what the shader takes) and fills the defaults. A shader
/// the registry does not know is a warning and its statement is dropped (exported scenes call
/// their renderer's own shaders), or an error with `strict`. Returns false on any error.
bool resolve_shader_calls(std::vector<ResolvedStatement>& statements,
                          const ShaderRegistry& registry, const fb::UserBufferDecls& user,
                          bool strict, Diagnostics& diags);

}  // namespace fbtrace::output
