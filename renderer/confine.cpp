// Confinement of --safe: real paths against the folders a scene may read and write.
#include "renderer/confine.h"

namespace fbtrace::render {

namespace fs = std::filesystem;

fs::path real_path(const fs::path& p) {
    std::error_code ec;
    fs::path real = fs::weakly_canonical(fs::absolute(p, ec), ec);
    return ec ? fs::absolute(p, ec).lexically_normal() : real;
}

namespace {

// Whether `p` is `root` or below it; both real paths.
bool below(const fs::path& p, const fs::path& root) {
    const fs::path rel = p.lexically_relative(root);
    return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

bool inside_any(const fs::path& p, const std::vector<fs::path>& roots) {
    const fs::path real = real_path(p);
    for (const fs::path& root : roots)
        if (below(real, root)) return true;
    return false;
}

std::vector<fs::path> read_roots(const fs::path& scene_dir,
                                 const std::vector<fs::path>& include_path) {
    std::vector<fs::path> roots{real_path(scene_dir.empty() ? fs::path(".") : scene_dir)};
    for (const fs::path& dir : include_path)
        roots.push_back(real_path(dir));
    return roots;
}

std::optional<std::string> confined_output(const std::string& file, const fs::path& outdir,
                                           std::string& problem) {
    const fs::path name(file);
    if (name.is_absolute()) {
        problem = "is an absolute path";
        return std::nullopt;
    }
    // Written without `..`: the kernel resolves "link/.." through the link, the check must not.
    const fs::path rel = name.lexically_normal();
    if (rel.empty() || *rel.begin() == ".." || rel == ".") {
        problem = "leaves the output folder";
        return std::nullopt;
    }
    const fs::path folder = outdir.empty() ? fs::path(".") : outdir;
    const fs::path target = folder / rel;
    std::error_code ec;
    if (fs::is_symlink(fs::symlink_status(target, ec))) {
        problem = "is a symbolic link";
        return std::nullopt;
    }
    if (!below(real_path(target), real_path(folder))) {
        problem = "leaves the output folder through a symbolic link";
        return std::nullopt;
    }
    return rel.string();
}

}  // namespace fbtrace::render
