// ShaderRegistry: built-in and linked output shaders (the only dlopen of the project).
#include "output/shader_registry.h"

#include <dlfcn.h>

#include <cstdlib>
#include <sstream>

#include "output/message.h"
#include "output/shaders/builtin.h"

namespace fbtrace::output {
namespace {

std::vector<std::filesystem::path> search_path() {
    std::vector<std::filesystem::path> dirs;
    const char* env = std::getenv("FBTRACE_SHADER_PATH");
    if (!env) return dirs;
    std::string s(env);
    std::size_t start = 0;
    while (start <= s.size()) {
        const std::size_t colon = s.find(':', start);
        const std::string part =
            s.substr(start, colon == std::string::npos ? colon : colon - start);
        if (!part.empty()) dirs.emplace_back(part);
        if (colon == std::string::npos) break;
        start = colon + 1;
    }
    return dirs;
}

std::string format_default(const FbParamDecl& p) {
    std::ostringstream out;
    if (p.type == FB_PARAM_STRING) return in_quotes(p.default_string ? p.default_string : "");
    const int n = p.type == FB_PARAM_COLOR           ? 4
                  : p.type == FB_PARAM_VECTOR        ? 3
                  : p.type == FB_PARAM_INTEGER_ARRAY ? p.default_count
                                                     : 1;
    if (p.type == FB_PARAM_INTEGER_ARRAY) out << "[";
    for (int i = 0; i < n; ++i) {
        if (i) out << (p.type == FB_PARAM_INTEGER_ARRAY ? ", " : " ");
        if (p.type == FB_PARAM_BOOLEAN)
            out << (p.defaults[i] != 0 ? "on" : "off");
        else
            out << p.defaults[i];
    }
    if (p.type == FB_PARAM_INTEGER_ARRAY) out << "]";
    return out.str();
}

}  // namespace

const char* param_type_name(int32_t type) {
    switch (type) {
        case FB_PARAM_SCALAR:
            return "scalar";
        case FB_PARAM_INTEGER:
            return "integer";
        case FB_PARAM_BOOLEAN:
            return "boolean";
        case FB_PARAM_COLOR:
            return "color";
        case FB_PARAM_VECTOR:
            return "vector";
        case FB_PARAM_STRING:
            return "string";
        case FB_PARAM_INTEGER_ARRAY:
            return "integer array";
        default:
            return "unknown";
    }
}

ShaderRegistry::ShaderRegistry() {
    Diagnostics ignored;
    add_library(builtin_shader_library(FB_SHADER_ABI_VERSION), "built-in", {}, ignored);
}

ShaderRegistry::~ShaderRegistry() {
    shaders_.clear();
    for (void* h : handles_)
        dlclose(h);
}

bool ShaderRegistry::add_library(const FbShaderLibrary* library, const std::string& origin,
                                 const SourceLoc& loc, Diagnostics& diags) {
    if (!library) {
        diags.error(loc, "shader library " + in_quotes(origin) +
                             " declined to serve fbtrace's shader ABI version " +
                             std::to_string(FB_SHADER_ABI_VERSION));
        return false;
    }
    if (library->abi_version != FB_SHADER_ABI_VERSION) {
        diags.error(loc, "shader library " + in_quotes(origin) +
                             " was built for fbtrace shader ABI version " +
                             std::to_string(library->abi_version) +
                             ", but this fbtrace has version " +
                             std::to_string(FB_SHADER_ABI_VERSION) +
                             "; rebuild it against output/fbtrace_shader.h");
        return false;
    }
    if (library->shader_count < 0 || (library->shader_count > 0 && !library->shaders)) {
        diags.error(loc, "shader library " + in_quotes(origin) + " has a malformed shader table");
        return false;
    }
    for (int32_t i = 0; i < library->shader_count; ++i) {
        const FbShaderDesc& d = library->shaders[i];
        if (!d.name || !*d.name || !d.run || d.param_count < 0 ||
            (d.param_count > 0 && !d.params)) {
            diags.error(loc, "shader library " + in_quotes(origin) + ": shader " +
                                 std::to_string(i) +
                                 " has no name, no run function or a malformed parameter list");
            return false;
        }
    }
    for (int32_t i = 0; i < library->shader_count; ++i)
        shaders_.push_back({&library->shaders[i], origin});
    return true;
}

bool ShaderRegistry::link(const std::string& path, const std::filesystem::path& scene_dir,
                          const SourceLoc& loc, const LinkPolicy& policy, Diagnostics& diags) {
    auto problem = [&](const std::string& message) {
        if (policy.strict)
            diags.error(loc, message);
        else
            diags.warning(loc, message);
        return false;
    };
    if (policy.safe) return problem("--safe: library " + in_quotes(path) + " is not loaded");
    std::filesystem::path found;
    const std::filesystem::path p(path);
    std::vector<std::filesystem::path> candidates;
    if (p.is_absolute()) {
        candidates.push_back(p);
    } else {
        candidates.push_back(scene_dir / p);
        for (const auto& dir : search_path())
            candidates.push_back(dir / p);
    }
    std::error_code ec;
    for (const auto& c : candidates)
        if (std::filesystem::is_regular_file(c, ec)) {
            // dlopen searches the system's folders for a name without a slash ("lib.so" beside
            // a scene given as "scene.mi"): the path it gets always names the folder.
            found = std::filesystem::absolute(c, ec);
            if (ec) found = c;
            break;
        }
    if (found.empty()) {
        std::string where;
        for (const auto& c : candidates) {
            if (!where.empty()) where += ", ";
            where += c.parent_path().empty() ? std::string(".") : c.parent_path().string();
        }
        return problem("cannot find shader library " + in_quotes(path) + " (searched: " + where +
                       "); its shaders are not available");
    }
    void* handle = dlopen(found.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* why = dlerror();
        return problem("cannot load shader library " + in_quotes(found.string()) + ": " +
                       (why ? why : "unknown reason"));
    }
    auto entry = reinterpret_cast<FbShaderEntry>(dlsym(handle, FB_SHADER_ENTRY_NAME));
    if (!entry) {
        dlclose(handle);
        return problem(in_quotes(found.string()) +
                       " is not an fbtrace shader library (it exports no " + FB_SHADER_ENTRY_NAME +
                       "); its shaders are not available");
    }
    handles_.push_back(handle);
    return add_library(entry(FB_SHADER_ABI_VERSION), found.string(), loc, diags);
}

const ShaderEntry* ShaderRegistry::find(std::string_view name) const {
    for (auto it = shaders_.rbegin(); it != shaders_.rend(); ++it)
        if (name == it->desc->name) return &*it;
    return nullptr;
}

std::string ShaderRegistry::table() const {
    std::string out;
    for (const ShaderEntry& e : shaders_) {
        const FbShaderDesc& d = *e.desc;
        out += std::string(d.name) + "  buffers " + in_quotes(d.buffers ? d.buffers : "") + "  (" +
               e.library + ")\n";
        if (d.description) out += "    " + std::string(d.description) + "\n";
        for (int32_t i = 0; i < d.param_count; ++i) {
            const FbParamDecl& p = d.params[i];
            out += "    " + in_quotes(p.name) + " " + param_type_name(p.type) + ", default " +
                   format_default(p);
            if (p.description) out += ": " + std::string(p.description);
            out += "\n";
        }
    }
    return out;
}

}  // namespace fbtrace::output
