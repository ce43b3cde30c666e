// Fuzz target `image`: the format registry's own readers (output/formats), through content
// detection as fbinfo and fbdiff find them, and each alone (docs/reliability.md "Fuzzing").
// The formats OpenImageIO decodes (library_reads) are left out: their readers are not ours.
//
// Input: one byte choosing the path, then the file's bytes. 0: detect_format on a name without
// an extension, then the reader it picks; 1..N: the N-th of our readers by itself (registry
// order, see readers() below). A reader that succeeds also has its file's layout read;
// multi-type readers read every layer too. A reader that fails must say why.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "output/byte_sink.h"
#include "output/formats/format.h"

namespace {

using fbtrace::output::FormatDesc;

// The readers fuzzed alone: every row with a reader of our own, in registry order.
const std::vector<const FormatDesc*>& readers() {
    static const std::vector<const FormatDesc*> list = [] {
        std::vector<const FormatDesc*> out;
        for (const FormatDesc& f : fbtrace::output::formats())
            if (f.read && !f.library_reads) out.push_back(&f);
        return out;
    }();
    return list;
}

// The path a format's input is read as: in a folder holding, for readers whose size comes from
// a file beside (Zpic), a 5 x 3 file of that sidecar format, written once by our own writer.
std::string input_path(const FormatDesc& f) {
    static const std::filesystem::path dir = [] {
        char name[] = "/tmp/fbtrace-fuzz-image-XXXXXX";
        if (!mkdtemp(name)) {
            std::perror("mkdtemp");
            std::abort();
        }
        return std::filesystem::path(name);
    }();
    if (f.sidecar.empty()) return (dir / "input").string();
    const FormatDesc* beside = fbtrace::output::find_format(f.sidecar);
    const std::filesystem::path sidecar = dir / ("input." + std::string(beside->extensions[0]));
    if (!std::filesystem::exists(sidecar)) {
        fbtrace::fb::TypedImage image;
        image.allocate(fbtrace::output::default_type(*beside), 5, 3);
        fbtrace::output::ByteSink sink;
        if (!sink.open_file(sidecar) || !beside->write(image, {}, sink) || !sink.commit()) {
            std::fprintf(stderr, "writing %s: %s\n", sidecar.c_str(), sink.error().c_str());
            std::abort();
        }
    }
    return (dir / ("input." + std::string(f.extensions[0]))).string();
}

void read_with(const FormatDesc& f, std::span<const std::uint8_t> bytes) {
    const std::string path = input_path(f);
    std::string error;
    if (f.read(bytes, path, error))
        (void)fbtrace::output::file_layout(f, bytes);
    else if (error.empty())
        __builtin_trap();
    if (f.read_layers) {
        error.clear();
        if (!f.read_layers(bytes, path, error) && error.empty()) __builtin_trap();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const std::span<const std::uint8_t> bytes(data + 1, size - 1);
    const std::size_t choice = data[0] % (readers().size() + 1);
    if (choice > 0) {
        read_with(*readers()[choice - 1], bytes);
        return 0;
    }
    const FormatDesc* f = fbtrace::output::detect_format(bytes, "input");
    if (f && !f->library_reads) read_with(*f, bytes);
    return 0;
}
