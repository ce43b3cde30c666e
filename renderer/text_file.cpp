// Reading a whole text file with a reason on failure.
#include "renderer/text_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <system_error>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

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

std::optional<MappedText> MappedText::map(const std::filesystem::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return std::nullopt;
    struct stat st {};
    void* data = MAP_FAILED;
    // An empty file cannot be mapped: read_text_file handles it.
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0)
        data = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ,
                      MAP_PRIVATE | MAP_POPULATE, fd, 0);
    ::close(fd);
    if (data == MAP_FAILED) return std::nullopt;
    return MappedText(static_cast<const char*>(data), static_cast<std::size_t>(st.st_size));
}

MappedText::MappedText(MappedText&& other) noexcept : data_(other.data_), size_(other.size_) {
    other.data_ = nullptr;
    other.size_ = 0;
}

MappedText::~MappedText() {
    if (data_) ::munmap(const_cast<char*>(data_), size_);
}

}  // namespace fbtrace::render
