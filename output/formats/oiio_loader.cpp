// Finds and loads libfbtrace_oiio.so the first time an OpenImageIO-backed path runs (the
// registry's trampolines in oiio_rows.cpp), once per process whichever thread asks first.
// Besides the output shader host, the only dlopen of the project.
#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "output/formats/oiio_module.h"
#include "output/message.h"

namespace fbtrace::output {
namespace {

namespace fs = std::filesystem;

/// Where the module may be, in order. FBTRACE_OIIO_MODULE, when set, is the only place tried:
/// an explicit choice that does not load must fail, not quietly load another build's module.
/// Else beside the executable (the build folder, an install next to the executables), the
/// installed layout's ../lib/fbtrace, and the build folder compiled in (test binaries run from
/// build/tests).
std::vector<fs::path> candidates() {
    if (const char* env = std::getenv("FBTRACE_OIIO_MODULE"); env && *env) return {fs::path(env)};
    std::vector<fs::path> paths;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        paths.push_back(exe.parent_path() / kOiioModuleFile);
        paths.push_back(
            (exe.parent_path() / "../lib/fbtrace" / kOiioModuleFile).lexically_normal());
    }
    const fs::path built = fs::path(FBTRACE_OIIO_BUILD_DIR) / kOiioModuleFile;
    if (std::find(paths.begin(), paths.end(), built) == paths.end()) paths.push_back(built);
    return paths;
}

/// dlerror()'s text without the path it often starts with (the message names it already).
std::string dl_reason(const fs::path& path) {
    const char* e = dlerror();
    std::string why = e ? e : "unknown dlopen failure";
    const std::string prefix = path.string() + ": ";
    if (why.compare(0, prefix.size(), prefix) == 0) why.erase(0, prefix.size());
    return why;
}

/// Opens `path` and asks its entry point for the table; nullptr with `why` set. Never closed:
/// OpenImageIO keeps threads and static state until the process ends.
const OiioModule* open_module(const fs::path& path, std::string& why) {
    // Lazy binding: RTLD_NOW would bind every symbol of the ~260 libraries OpenImageIO brings,
    // not only the ones called (measured: fbbench --startup, the exr render).
    void* handle = dlopen(path.c_str(), RTLD_LAZY | RTLD_LOCAL);
    if (!handle) {
        why = dl_reason(path);
        return nullptr;
    }
    const auto entry = reinterpret_cast<OiioEntryFn>(dlsym(handle, kOiioEntryName));
    const OiioModule* m = entry ? entry() : nullptr;
    if (!m || m->version != kOiioModuleVersion || m->size != sizeof(OiioModule)) {
        why = entry ? "a module of another fbtrace build (its table differs)"
                    : std::string("no entry point ") + kOiioEntryName;
        dlclose(handle);
        return nullptr;
    }
    return m;
}

/// The module, or why no candidate loaded: "PATH (why); PATH (why)".
struct Loaded {
    const OiioModule* module = nullptr;
    std::string tried;
};

const Loaded& loaded() {
    static Loaded result;
    static std::once_flag once;
    std::call_once(once, [] {
        for (const fs::path& p : candidates()) {
            std::string why;
            result.module = open_module(p, why);
            if (result.module) return;
            if (!result.tried.empty()) result.tried += "; ";
            result.tried += p.string() + " (" + why + ")";
        }
    });
    return result;
}

}  // namespace

const OiioModule* oiio_module(std::string_view keyword, std::string& error) {
    const Loaded& l = loaded();
    if (!l.module)
        error = "format " + in_quotes(keyword) + " needs OpenImageIO, but " + kOiioModuleFile +
                " cannot be loaded: tried " + l.tried;
    return l.module;
}

}  // namespace fbtrace::output
