// fbgen-mesh: writes a procedural mesh (benchmarks, demo meshes, large test inputs) as OBJ, or
// with --mi as a .mi file holding `object "blob"` with a trilist.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tools/mesh_gen.h"

int main(int argc, char** argv) {
    std::size_t triangles = 0;
    std::string out;
    bool mi = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--triangles" && i + 1 < argc)
            triangles = std::strtoull(argv[++i], nullptr, 10);
        else if (a == "--mi")
            mi = true;
        else if (out.empty() && !a.empty() && a[0] != '-')
            out = a;
        else
            triangles = 0, out.clear(), i = argc;
    }
    if (triangles == 0 || out.empty()) {
        std::fprintf(stderr, "usage: fbgen-mesh --triangles N [--mi] OUT.obj|OUT.mi\n");
        return 2;
    }
    std::size_t written = 0;
    std::string error;
    const bool ok = mi ? fbtrace::tools::write_blob_mi(out, "blob", triangles, written, error)
                       : fbtrace::tools::write_blob_obj(out, triangles, written, error);
    if (!ok) {
        std::fprintf(stderr, "fbgen-mesh: error: %s\n", error.c_str());
        return 1;
    }
    std::printf("%s: %zu triangles\n", out.c_str(), written);
    return 0;
}
