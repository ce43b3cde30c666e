// fbview: a render's image files (and its samples file) as one self-contained HTML page with
// a pixel probe and the samples each rule combined (docs/fbview.md).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "framebuffers/sample_file.h"
#include "output/byte_sink.h"
#include "tools/image_io.h"
#include "tools/view_page.h"

namespace {

using namespace fbtrace;
namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: fbview DIR|FILE... [--samples FILE.fbs] -o PAGE.html [--title TEXT]\n"
    "              [--command TEXT]\n";

constexpr const char* kHelp =
    "Writes one HTML page that shows every image of a render: each drawn as fbsheet draws it,\n"
    "zoomable to the pixel, with a probe that shows every file's exact value under the\n"
    "pointer (labels as integers, depths in full precision, the stored integers of 8- and\n"
    "16-bit files). With the samples file of `fbtrace --keep-samples`, the page also shows a\n"
    "pixel's samples where they fell, their values, and what each rule (- and + of every\n"
    "buffer, coverage and the majority label, the filter's weights) made of them. The page\n"
    "needs no server and no network: everything is inside it.\n"
    "  DIR              a render's output folder: its image files (and its one .fbs file, if\n"
    "                   --samples is not given)\n"
    "  --samples FILE   the samples file (fbtrace --keep-samples FILE)\n"
    "  -o PAGE.html     the page to write (required)\n"
    "  --title TEXT     the page's title (default: the folder's name)\n"
    "  --command TEXT   a line shown beside the title: how the render was made\n"
    "Exit codes: 0 written, 1 the page could not be written, 2 bad usage or a bad input file.\n";

struct Request {
    std::vector<std::string> inputs;
    std::string samples;
    std::string page;
    std::string title;
    std::string command;
};

std::optional<int> read_args(int argc, char** argv, Request& r) {
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        std::string* value = a == "-o"          ? &r.page
                             : a == "--samples" ? &r.samples
                             : a == "--title"   ? &r.title
                             : a == "--command" ? &r.command
                                                : nullptr;
        if (value) {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "fbview: error: %s needs a value\n%s", a.c_str(), kUsage);
                return 2;
            }
            *value = argv[++i];
        } else if (a == "--help" || a == "-h") {
            std::printf("%s%s", kUsage, kHelp);
            return 0;
        } else if (a.size() > 1 && a[0] == '-') {
            std::fprintf(stderr, "fbview: error: unknown option \"%s\"\n%s", a.c_str(), kUsage);
            return 2;
        } else {
            r.inputs.push_back(a);
        }
    }
    if (r.inputs.empty() || r.page.empty()) {
        std::fprintf(stderr, "fbview: error: %s\n%s",
                     r.inputs.empty() ? "no folder or file given" : "no -o PAGE.html given",
                     kUsage);
        return 2;
    }
    return std::nullopt;
}

// The image files of the inputs (a folder: those fbtrace reads, sorted by name) with their
// names on the page; a folder's .fbs files go to `samples`.
bool list_inputs(const Request& r, std::vector<std::pair<fs::path, std::string>>& images,
                 std::vector<fs::path>& samples) {
    for (const std::string& in : r.inputs) {
        std::error_code ec;
        if (!fs::is_directory(in, ec)) {
            images.emplace_back(in, fs::path(in).filename().string());
            continue;
        }
        std::vector<fs::path> found;
        for (fs::directory_iterator it(in, ec), end; !ec && it != end; it.increment(ec)) {
            if (!it->is_regular_file(ec)) continue;
            if (it->path().extension() == ".fbs") {
                samples.push_back(it->path());
                continue;
            }
            if (tools::is_readable_image(it->path())) found.push_back(it->path());
        }
        if (ec) {
            std::fprintf(stderr, "fbview: error: %s: cannot list: %s\n", in.c_str(),
                         ec.message().c_str());
            return false;
        }
        std::sort(found.begin(), found.end());
        for (const fs::path& p : found)
            images.emplace_back(p, p.filename().string());
    }
    std::sort(samples.begin(), samples.end());
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    Request r;
    if (std::optional<int> done = read_args(argc, argv, r)) return *done;
    std::vector<std::pair<fs::path, std::string>> images;
    std::vector<fs::path> found_samples;
    if (!list_inputs(r, images, found_samples)) return 2;
    if (r.samples.empty() && found_samples.size() > 1) {
        std::fprintf(stderr,
                     "fbview: error: %zu samples files in the folder: name one with "
                     "--samples\n",
                     found_samples.size());
        return 2;
    }
    if (r.samples.empty() && found_samples.size() == 1) r.samples = found_samples[0].string();

    // Read everything first: one bad file means no page, and every bad file is named.
    std::vector<fs::path> paths;
    for (const auto& image : images)
        paths.push_back(image.first);
    std::vector<tools::LoadedFile> loaded;
    bool ok = tools::load_files(paths, "fbview", loaded);
    std::vector<tools::ViewFile> files;
    if (ok)  // then one per image, in order
        for (std::size_t i = 0; i < loaded.size(); ++i)
            files.push_back({images[i].second, std::move(loaded[i])});
    std::vector<fb::SampleFrame> frames;
    if (!r.samples.empty()) {
        std::string error;
        auto read = fb::read_sample_file(r.samples, error);
        if (!read) {
            std::fprintf(stderr, "fbview: error: %s\n", error.c_str());
            ok = false;
        } else {
            frames = std::move(*read);
        }
    }
    if (!ok) return 2;
    if (files.empty() && frames.empty()) {
        std::fprintf(stderr, "fbview: error: no image files and no samples to show\n");
        return 2;
    }
    std::string title = r.title;
    if (title.empty()) {
        const fs::path first(r.inputs[0]);
        title = (first.has_filename() ? first : first.parent_path()).filename().string();
    }
    std::string error;
    const std::optional<std::string> json =
        tools::view_json(title, r.command, files, frames, error);
    if (!json) {
        std::fprintf(stderr, "fbview: error: %s\n", error.c_str());
        return 2;
    }
    const std::string page = tools::view_page(*json);
    output::ByteSink sink;
    if (!sink.open_file(r.page)) {
        std::fprintf(stderr, "fbview: error: %s\n", sink.error().c_str());
        return 1;
    }
    sink.put_bytes(page.data(), page.size());
    if (!sink.commit()) {
        std::fprintf(stderr, "fbview: error: %s\n", sink.error().c_str());
        return 1;
    }
    return 0;
}
