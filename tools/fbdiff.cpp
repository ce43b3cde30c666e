// fbdiff: compares two images channel by channel (after mental ray's imf_diff):
// fbdiff A B [--threshold T]. Values are compared as the files mean them (8- and 16-bit as
// 0..1, floats as they are, labels exactly). Exit 0 if no difference exceeds T (default 0),
// 1 if one does or the images differ in size or kind, 2 on errors.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tools/image_diff.h"
#include "tools/image_io.h"

int main(int argc, char** argv) {
    using namespace fbtrace;
    std::vector<std::string> files;
    double threshold = 0;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--threshold" && i + 1 < argc) {
            char* end = nullptr;
            threshold = std::strtod(argv[++i], &end);
            if (*end || !(threshold >= 0)) {
                std::fprintf(stderr, "fbdiff: error: --threshold needs a number >= 0\n");
                return 2;
            }
        } else if (a == "--help" || a == "-h") {
            std::printf("usage: fbdiff A B [--threshold T]\n");
            return 0;
        } else {
            files.push_back(a);
        }
    }
    if (files.size() != 2) {
        std::fprintf(stderr, "usage: fbdiff A B [--threshold T]\n");
        return 2;
    }
    std::string error;
    std::optional<tools::LoadedImage> images[2];
    for (int k = 0; k < 2; ++k) {
        images[k] = tools::load_image(files[static_cast<std::size_t>(k)], error);
        if (!images[k]) {
            std::fprintf(stderr, "fbdiff: error: %s\n", error.c_str());
            return 2;
        }
    }
    const auto diff = tools::diff_images(images[0]->image, images[1]->image, threshold, error);
    if (!diff) {
        std::fprintf(stderr, "fbdiff: error: %s\n", error.c_str());
        return 2;
    }
    std::fputs(tools::format_diff(*diff).c_str(), stdout);
    return diff->within() ? 0 : 1;
}
