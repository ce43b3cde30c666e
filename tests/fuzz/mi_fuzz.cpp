// Fuzz target `mi`: the .mi lexer and parser, then every frame's validation and plan (output
// and framebuffer statements, shader parameters, user buffers) as a render checks them, with
// `$include` read from files carried in the input itself (docs/reliability.md "Fuzzing").
//
// Input: the main scene, then any number of files, each after a line "#%file NAME" (a comment
// to the .mi lexer, so real scenes are seeds as they are). Includes resolve in the folder
// /fuzz, where the main scene is "/fuzz/main.mi"; nothing is read from disk.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

#include "renderer/mi/lexer.h"
#include "renderer/mi/parser.h"
#include "renderer/session.h"
#include "tests/fuzz/fuzz_messages.h"

namespace {

constexpr std::string_view kFileMark = "#%file ";

// The input's files by path, as the lexer asks for them.
class InputFiles : public fbtrace::mi::IncludeFiles {
  public:
    bool exists(const std::filesystem::path& path) const override {
        return files_.count(path.lexically_normal().string()) > 0;
    }
    std::optional<std::string> read(const std::filesystem::path& path,
                                    std::string& reason) const override {
        const auto it = files_.find(path.lexically_normal().string());
        if (it != files_.end()) return it->second;
        reason = "no such file in the input";
        return std::nullopt;
    }
    void add(std::string_view name, std::string_view text) {
        files_[(std::filesystem::path("/fuzz") / std::string(name)).lexically_normal().string()] =
            std::string(text);
    }

  private:
    std::map<std::string, std::string> files_;
};

// Where the next "#%file " line at or after `from` (a line start) begins, or npos.
std::size_t next_mark(std::string_view input, std::size_t from) {
    for (std::size_t at = from; at < input.size();) {
        if (input.compare(at, kFileMark.size(), kFileMark) == 0) return at;
        const std::size_t newline = input.find('\n', at);
        if (newline == std::string_view::npos) break;
        at = newline + 1;
    }
    return std::string_view::npos;
}

// Splits `input` at its "#%file NAME" lines: returns the main scene, the rest go to `files`.
std::string_view split(std::string_view input, InputFiles& files) {
    std::size_t mark = next_mark(input, 0);
    const std::string_view main = input.substr(0, mark);
    while (mark != std::string_view::npos) {
        const std::size_t newline = std::min(input.find('\n', mark), input.size());
        const std::string_view name =
            input.substr(mark + kFileMark.size(), newline - mark - kFileMark.size());
        const std::size_t body = std::min(newline + 1, input.size());
        mark = next_mark(input, body);
        files.add(name, input.substr(body, std::min(mark, input.size()) - body));
    }
    return main;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view input(reinterpret_cast<const char*>(data), size);
    InputFiles files;
    const std::string_view main = split(input, files);
    fbtrace::mi::ParseOptions parse;
    parse.include_path = {"/fuzz/include"};
    parse.include_files = &files;
    fbtrace::render::SessionOptions options;
    options.safe = true;  // `link` loads nothing
    fbtrace::Diagnostics diags;
    fbtrace::render::check_scene_text(main, "main.mi", "/fuzz", parse, options, diags);
    fbtrace::fuzz::report(diags);
    return 0;
}
