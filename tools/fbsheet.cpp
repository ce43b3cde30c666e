// fbsheet: one PNG contact sheet of a render's buffers (after mental ray's imf_disp):
// fbsheet FILE|DIR... -o SHEET.png [--columns N] [--size W]. Each image (each layer of a
// multi-buffer file) is drawn by its kind and captioned; a folder stands for its image files
// sorted by name. Exit 0 when the sheet is written, 2 on bad usage or any unreadable file
// (then nothing is written).
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "tools/contact_sheet.h"
#include "tools/image_io.h"

namespace {

using namespace fbtrace;
namespace fs = std::filesystem;

constexpr const char* kUsage = "usage: fbsheet FILE|DIR... -o SHEET.png [--columns N] [--size W]\n";

constexpr const char* kHelp =
    "Draws every image into one PNG, in the order given (a folder: its image files sorted by\n"
    "name), each captioned with its file name and type:\n"
    "  colour clamped to 0..1 and sRGB-encoded over a checkerboard where alpha < 1; alpha and\n"
    "  coverage grey; depth a grey ramp, near bright, no hit (z = 0) blue; normals as RGB\n"
    "  (n*0.5+0.5); motion as a colour wheel (hue = direction, value = length; raster motion\n"
    "  layers: of their x and y); labels as hashed colours, 0 black; bit masks black and\n"
    "  white.\n"
    "  -o SHEET.png    the sheet to write (required)\n"
    "  --columns N     cells per row (default: a near-square grid)\n"
    "  --size W        cell width in pixels, 32-4096 (default: the widest image, at most 320)\n";

/// The image files of `dir` (formats fbtrace reads, by content or extension), sorted by name.
bool folder_images(const fs::path& dir, std::vector<fs::path>& out) {
    std::error_code ec;
    std::vector<fs::path> found;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        if (!it->is_regular_file(ec)) continue;
        if (tools::is_readable_image(it->path())) found.push_back(it->path());
    }
    if (ec) {
        std::fprintf(stderr, "fbsheet: error: %s: cannot list: %s\n", dir.string().c_str(),
                     ec.message().c_str());
        return false;
    }
    std::sort(found.begin(), found.end(),
              [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
    if (found.empty()) {
        std::fprintf(stderr, "fbsheet: error: %s: no image files in the folder\n",
                     dir.string().c_str());
        return false;
    }
    out.insert(out.end(), found.begin(), found.end());
    return true;
}

bool parse_int(const char* s, int lo, int hi, int& out) {
    const char* end = s + std::char_traits<char>::length(s);
    const auto [p, ec] = std::from_chars(s, end, out);
    return ec == std::errc() && p == end && out >= lo && out <= hi;
}

// What the command line asks for.
struct SheetRequest {
    std::vector<std::string> inputs;
    std::string sheet_path;
    tools::SheetOptions options;
};

// Reads the arguments into `request`: an exit code when the run ends there (help, or a usage
// error reported), nullopt to draw.
std::optional<int> read_args(int argc, char** argv, SheetRequest& request) {
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "-o" && i + 1 < argc) {
            request.sheet_path = argv[++i];
        } else if (a == "--columns" && i + 1 < argc) {
            if (!parse_int(argv[++i], 1, 1000, request.options.columns)) {
                std::fprintf(stderr, "fbsheet: error: --columns needs a whole number 1-1000\n");
                return 2;
            }
        } else if (a == "--size" && i + 1 < argc) {
            if (!parse_int(argv[++i], tools::kMinCellWidth, tools::kMaxCellWidth,
                           request.options.cell_width)) {
                std::fprintf(stderr, "fbsheet: error: --size needs a whole number %d-%d\n",
                             tools::kMinCellWidth, tools::kMaxCellWidth);
                return 2;
            }
        } else if (a == "--help" || a == "-h") {
            std::printf("%s%s", kUsage, kHelp);
            return 0;
        } else if (a.size() > 1 && a[0] == '-') {
            std::fprintf(stderr, "fbsheet: error: unknown option or missing value \"%s\"\n%s",
                         a.c_str(), kUsage);
            return 2;
        } else {
            request.inputs.push_back(a);
        }
    }
    if (request.inputs.empty() || request.sheet_path.empty()) {
        std::fprintf(stderr, "%s", kUsage);
        return 2;
    }
    return std::nullopt;
}

// The files the inputs name, a folder standing for its images; false after reporting a
// folder that cannot be listed or holds none (the other inputs are still listed).
bool input_files(const std::vector<std::string>& inputs, std::vector<fs::path>& files) {
    bool ok = true;
    for (const std::string& in : inputs) {
        std::error_code ec;
        if (fs::is_directory(in, ec))
            ok = folder_images(in, files) && ok;
        else
            files.emplace_back(in);
    }
    return ok;
}

// One captioned cell per image (per layer of a multi-buffer file).
std::vector<tools::SheetCell> sheet_cells(const std::vector<fs::path>& files,
                                          const std::vector<tools::LoadedFile>& loaded) {
    std::vector<tools::SheetCell> cells;
    for (std::size_t i = 0; i < loaded.size(); ++i) {
        for (const output::ImageLayer& layer : loaded[i].layers) {
            tools::SheetCell cell;
            cell.image = &layer.image;
            cell.visual = tools::visual_of(layer);
            cell.title = files[i].filename().string();
            if (loaded[i].layered) cell.title += " " + layer.label;
            cell.detail = std::string(fb::data_type(layer.image.type).name) + ": " +
                          std::string(tools::legend(cell.visual));
            // A Cryptomatte gets a second picture: how much of each pixel its first id holds.
            const bool ranks = cell.visual == tools::Visual::kCryptomatte;
            cells.push_back(cell);
            if (ranks) {
                cell.visual = tools::Visual::kRankCoverage;
                cell.detail = std::string(fb::data_type(layer.image.type).name) + ": " +
                              std::string(tools::legend(cell.visual));
                cells.push_back(std::move(cell));
            }
        }
    }
    return cells;
}

}  // namespace

int main(int argc, char** argv) {
    SheetRequest request;
    if (std::optional<int> done = read_args(argc, argv, request)) return *done;
    std::vector<fs::path> files;
    const bool listed = input_files(request.inputs, files);
    // Read everything first: one bad file means no sheet, and every bad file is named.
    std::vector<tools::LoadedFile> loaded;
    const bool read = tools::load_files(files, "fbsheet", loaded);
    if (!listed || !read) return 2;
    std::string error;
    const std::optional<tools::Canvas> sheet =
        tools::make_sheet(sheet_cells(files, loaded), request.options, error);
    if (!sheet) {
        std::fprintf(stderr, "fbsheet: error: %s\n", error.c_str());
        return 2;
    }
    const output::FormatDesc* png = output::find_format("png");
    if (!png || !tools::save_image(request.sheet_path, *png, tools::to_image(*sheet), {}, error)) {
        std::fprintf(stderr, "fbsheet: error: %s\n",
                     error.empty() ? "no png writer" : error.c_str());
        return 1;
    }
    return 0;
}
