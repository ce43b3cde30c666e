// ShaderRegistry: the output shaders a render can call — the built-in library and the
// libraries a scene links (the only dlopen of the project), all through the C ABI of
// output/fbtrace_shader.h.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "framebuffers/base/diagnostics.h"
#include "output/fbtrace_shader.h"

namespace fbtrace::output {

/// One shader the registry can run.
struct ShaderEntry {
    const FbShaderDesc* desc = nullptr;
    std::string library;  // "built-in" or the library's path
};

/// How strictly link problems are treated (DESIGN.md: --safe, --strict).
struct LinkPolicy {
    bool safe = false;    // load no native library at all
    bool strict = false;  // a missing or foreign library is an error, not a warning
};

class ShaderRegistry {
  public:
    /// A registry holding the built-in shaders.
    ShaderRegistry();
    ~ShaderRegistry();
    ShaderRegistry(const ShaderRegistry&) = delete;
    ShaderRegistry& operator=(const ShaderRegistry&) = delete;

    /// Adds the shaders of an already loaded library table (the built-ins, tests). Returns
    /// false after reporting at `loc` if the table is unusable (ABI version, empty names).
    bool add_library(const FbShaderLibrary* library, const std::string& origin,
                     const SourceLoc& loc, Diagnostics& diags);

    /// A `link "path"` statement: finds the file (absolute; else relative to `scene_dir`,
    /// then each folder of FBTRACE_SHADER_PATH), loads it and adds its shaders. A missing
    /// file or a library without the fbtrace entry point is a warning (an error with
    /// `strict`): exported scenes link their renderer's own libraries. A library built for
    /// another ABI version is an error naming the library and both versions. With `safe`
    /// nothing is loaded (a warning).
    bool link(const std::string& path, const std::filesystem::path& scene_dir, const SourceLoc& loc,
              const LinkPolicy& policy, Diagnostics& diags);

    /// The shader called `name` (the last library that defines it wins), or nullptr.
    const ShaderEntry* find(std::string_view name) const;

    /// Every shader, in registration order.
    const std::vector<ShaderEntry>& shaders() const { return shaders_; }

    /// The table `fbtrace --list-shaders` prints: name, buffers, parameters with types and
    /// defaults, library.
    std::string table() const;

  private:
    std::vector<ShaderEntry> shaders_;
    std::vector<void*> handles_;  // dlopen handles, closed on destruction
};

/// The name of a parameter type as messages and tables print it ("scalar", "color", ...).
const char* param_type_name(int32_t type);

}  // namespace fbtrace::output
