// ByteSink: checked big/little-endian puts into memory or into a file written atomically.
#include "output/byte_sink.h"

#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace fbtrace::output {
namespace {

std::string system_reason() {
    return std::strerror(errno);
}

// The process's file-creation mask. umask() is read only by setting it, and files are written
// from several threads at once, so it is read once (a static's initialisation runs on one
// thread while the others wait).
mode_t creation_mask() {
    static const mode_t mask = [] {
        const mode_t m = umask(0);
        umask(m);
        return m;
    }();
    return mask;
}

}  // namespace

ByteSink::~ByteSink() {
    abandon();
}

bool ByteSink::open_file(const std::filesystem::path& path) {
    target_ = path;
    std::filesystem::path dir = path.parent_path();
    if (dir.empty()) dir = ".";
    std::string leaf = ".";
    leaf += path.filename().string();
    leaf += ".tmp.";
    leaf.append(6, 'X');  // mkstemp's template
    std::string pattern = (dir / leaf).string();
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    const int fd = mkstemp(name.data());
    if (fd < 0) {
        fail(path.string() + ": cannot create a temporary file in " + dir.string() + ": " +
             system_reason());
        return false;
    }
    temp_ = name.data();
    // mkstemp creates 0600; give the file the permissions a plain fopen would.
    fchmod(fd, 0666 & ~creation_mask());
    file_ = fdopen(fd, "wb");
    if (!file_) {
        fail(path.string() + ": cannot open " + temp_.string() + ": " + system_reason());
        close(fd);
        std::remove(temp_.c_str());
        temp_.clear();
        return false;
    }
    return true;
}

void ByteSink::fail(std::string message) {
    if (error_.empty()) error_ = std::move(message);
}

void ByteSink::put_f32_be(float v) {
    put_u32_be(std::bit_cast<std::uint32_t>(v));
}

void ByteSink::put_bytes(std::span<const std::uint8_t> bytes) {
    buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
    flush_if_needed();
}

void ByteSink::put_bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    put_bytes(std::span<const std::uint8_t>(p, n));
}

void ByteSink::put_zeros(std::size_t n) {
    buffer_.insert(buffer_.end(), n, 0);
    flush_if_needed();
}

bool ByteSink::flush() {
    if (!file_ || !ok()) return ok();
    if (!buffer_.empty() &&
        std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
        fail(target_.string() + ": cannot write " + temp_.string() + ": " + system_reason());
        return false;
    }
    flushed_ += buffer_.size();
    buffer_.clear();
    return true;
}

bool ByteSink::commit() {
    if (!file_) return ok();
    flush();
    if (ok() && std::fflush(file_) != 0)
        fail(target_.string() + ": cannot write " + temp_.string() + ": " + system_reason());
    if (std::fclose(file_) != 0 && ok())
        fail(target_.string() + ": cannot close " + temp_.string() + ": " + system_reason());
    file_ = nullptr;
    if (ok() && std::rename(temp_.c_str(), target_.c_str()) != 0)
        fail(target_.string() + ": cannot rename " + temp_.string() + ": " + system_reason());
    if (!ok()) {
        std::remove(temp_.c_str());
        temp_.clear();
        return false;
    }
    temp_.clear();
    return true;
}

void ByteSink::abandon() {
    if (file_) {
        std::fclose(file_);
        file_ = nullptr;
    }
    if (!temp_.empty()) {
        std::remove(temp_.c_str());
        temp_.clear();
    }
}

}  // namespace fbtrace::output
