// fbgen-mesh: writes a procedural OBJ mesh (benchmarks, demo meshes, large test inputs).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tools/mesh_gen.h"

int main(int argc, char** argv) {
    std::size_t triangles = 0;
    std::string out;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--triangles" && i + 1 < argc)
            triangles = std::strtoull(argv[++i], nullptr, 10);
        else if (out.empty() && !a.empty() && a[0] != '-')
            out = a;
        else
            triangles = 0, out.clear(), i = argc;
    }
    if (triangles == 0 || out.empty()) {
        std::fprintf(stderr, "usage: fbgen-mesh --triangles N OUT.obj\n");
        return 2;
    }
    std::size_t written = 0;
    std::string error;
    if (!fbtrace::tools::write_blob_obj(out, triangles, written, error)) {
        std::fprintf(stderr, "fbgen-mesh: error: %s\n", error.c_str());
        return 1;
    }
    std::printf("%s: %zu triangles\n", out.c_str(), written);
    return 0;
}
