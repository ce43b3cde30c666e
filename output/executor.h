// Executor: runs validated output statements in order on the resolved frame buffers
// (SPEC.md §3): file statements convert and write; a failing statement never stops or
// damages the others.
#pragma once

#include <filesystem>
#include <vector>

#include "framebuffers/base/diagnostics.h"
#include "framebuffers/convert.h"
#include "framebuffers/frame_buffer_set.h"
#include "output/fbtrace_shader.h"
#include "output/validate.h"

namespace fbtrace::output {

struct ExecuteSettings {
    std::filesystem::path outdir;  // relative file names resolve here; empty: current folder
    fb::ConvertOptions convert;
    bool output_shaders = true;  // options `output on|off`
    fb::UserBufferDecls user;    // types and contents of fb0..fb7, for shaders
    FbCamera camera{};           // the rendering camera, for shaders
    int frame = 0;
    const std::array<fb::CryptoNames, 3>* crypto = nullptr;  // fb::Plan::crypto (manifests)
};

struct ExecuteResult {
    bool ok = true;  // false if any statement failed
    std::vector<std::filesystem::path> written;
};

/// Runs `statements` in order on `buffers`. Shader statements (resolved by
/// resolve_shader_calls) run their shader on every buffer, in place; with `output off` they are
/// skipped. From the first shader on, 8- and 16-bit buffers hold clamped, quantized values
/// (fb::hold_precision), before and after each shader. Each file is written to a temporary name in
/// its folder and renamed, so a failure leaves no partial file and earlier files intact; a failure
/// is reported with the statement's location and the next statement still runs.
ExecuteResult execute(const std::vector<ResolvedStatement>& statements, fb::FrameBufferSet& buffers,
                      const ExecuteSettings& settings, Diagnostics& diags);

/// Before rendering: creates `outdir` and the folders the file statements write into (like
/// mkdir -p) and checks that each can be written. Every statement whose folder cannot be made
/// or written is reported; returns true if there was none.
bool prepare_folders(const std::vector<ResolvedStatement>& statements,
                     const std::filesystem::path& outdir, Diagnostics& diags);

/// Where a statement's file goes: `file` if absolute, else under `outdir`.
std::filesystem::path output_path(const std::filesystem::path& outdir, const std::string& file);

}  // namespace fbtrace::output
