// Reading a whole text file with a reason on failure.
#include "renderer/text_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <system_error>

namespace fbtrace::render {

std::optional<std::string> read_text_file(const std::filesystem::path& path, std::string& reason) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        reason = "is a directory";
        return std::nullopt;
    }
    errno = 0;
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
    if (!f) {
        reason = errno ? std::strerror(errno) : "cannot open";
        return std::nullopt;
    }
    // One allocation of the file's size (large meshes: growing by appends copies and faults
    // in several times the file), then whatever else the file still holds.
    std::string text;
    const auto size = std::filesystem::file_size(path, ec);
    if (!ec && size > 0) {
        text.resize(static_cast<std::size_t>(size));
        text.resize(std::fread(text.data(), 1, text.size(), f.get()));
    }
    char buf[65536];
    for (;;) {
        const std::size_t n = std::fread(buf, 1, sizeof buf, f.get());
        text.append(buf, n);
        if (n < sizeof buf) break;
    }
    if (std::ferror(f.get())) {
        reason = errno ? std::strerror(errno) : "read error";
        return std::nullopt;
    }
    return text;
}

}  // namespace fbtrace::render
