// Fuzz target `obj`: load_obj (renderer/obj_loader.h) on the input as an OBJ file, by the
// chunked parallel parse (small chunks, so short inputs cross chunk edges) and by the
// sequential one (docs/reliability.md "Fuzzing"). load_obj reads a path: the input goes into a
// memory file (memfd), read through /proc/self/fd.
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "renderer/obj_loader.h"

namespace {

// The memory file, made once and rewritten for every input.
int memory_file() {
    static const int fd = [] {
        const int f = memfd_create("fuzz.obj", 0);
        if (f < 0) {
            std::perror("memfd_create");
            std::abort();
        }
        return f;
    }();
    return fd;
}

void load(const std::string& path, const fbtrace::render::ObjReadSettings& settings) {
    fbtrace::Diagnostics diags;
    int next_material = 0;
    (void)fbtrace::render::load_obj(
        path, [&](const std::string&) { return next_material++ % 4; }, {"scene.mi", 1, 1}, diags,
        settings);
    (void)diags.format();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const int fd = memory_file();
    if (ftruncate(fd, 0) != 0 ||
        (size > 0 && pwrite(fd, data, size, 0) != static_cast<ssize_t>(size))) {
        std::perror("writing the memory file");
        std::abort();
    }
    const std::string path = "/proc/self/fd/" + std::to_string(fd);
    fbtrace::render::ObjReadSettings chunked;
    // Chunks of 64 bytes or more, at most 16: short files cross chunk edges, long ones are not
    // slowed by thousands of tasks.
    chunked.chunk_bytes = std::max<std::size_t>(64, size / 16);
    load(path, chunked);
    fbtrace::render::ObjReadSettings sequential;
    sequential.sequential = true;
    load(path, sequential);
    return 0;
}
