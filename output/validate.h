// Validation of the camera's output statements against the format registry and the user
// frame buffers (SPEC.md §3), before anything is rendered.
#pragma once

#include <memory>
#include <vector>

#include "framebuffers/base/diagnostics.h"
#include "framebuffers/plan.h"
#include "output/formats/format.h"
#include "output/statement.h"

namespace fbtrace::output {

/// A file or shader statement after validation, in execution order.
struct ShaderCall;

struct ResolvedStatement {
    OutputStatement statement;               // as the scene wrote it (kind kFile or kShader)
    std::vector<TypeItem> items;             // its type list; a file statement without one gets
                                             // the format's default type
    const FormatDesc* format = nullptr;      // file statements: the registry row
    std::vector<fb::UserContent> contents;   // per item: a user buffer's content (else kMaterial)
    std::shared_ptr<const ShaderCall> call;  // shader statements: see resolve_shader_calls()
};

/// Checks every statement in order and reports every error, not just the first. File
/// statements: the format exists; the file name is not empty; the type list parses and has
/// one item (unless the format is multi_type, whose items must not share a channel name; the
/// error names the formats that are); each type is accepted by the format (a format with
/// beside types: exactly one accepted item and at most one of each beside type, as iff's
/// "rgba,z"); the format can hold a `width` × `height` image;
/// `quality` (1..100) and `compress` are ones the format knows (warnings where it has no such
/// setting). Shader statements are kept with their parameters (only their type list is checked
/// here). A bare `output` drops the statements before it. Returns true if there was no error;
/// `out` then holds the statements to execute (on errors, those that were valid).
bool validate_statements(const std::vector<OutputStatement>& statements,
                         const fb::UserBufferDecls& user, int width, int height, Diagnostics& diags,
                         std::vector<ResolvedStatement>& out);

}  // namespace fbtrace::output
