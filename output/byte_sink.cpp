// ByteSink: checked big/little-endian puts into memory or into a file written atomically.
#include "output/byte_sink.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <string_view>
#include <utility>
#include <vector>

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

// True for "PID.XXXXXX" naming a process that no longer exists here (kill(2): ESRCH; EPERM
// means it lives under another user).
bool writer_is_gone(std::string_view rest) {
    const std::size_t dot = rest.find('.');
    if (dot == 0 || dot == std::string_view::npos || rest.size() - dot - 1 != 6) return false;
    pid_t pid = 0;
    for (const char c : rest.substr(0, dot)) {
        if (c < '0' || c > '9' || pid > 99999999) return false;
        pid = pid * 10 + (c - '0');
    }
    return pid > 0 && pid != getpid() && kill(pid, 0) != 0 && errno == ESRCH;
}

// The temporaries a killed writer left in a folder: ".LEAF.tmp.PID.XXXXXX" whose process is
// gone. Each folder is read once per process, when its first file opens, so that a run writing
// thousands of files into one folder does not read it once per file; a writer that dies later
// leaves its temporary to the next run. Keyed by the folder's device and inode.
class StaleTemporaries {
public:
    /// The stale temporaries in `dir` named `prefix`PID.XXXXXX, taken off the list.
    std::vector<std::string> take(const std::filesystem::path& dir, const std::string& prefix) {
        struct stat st {};
        if (stat(dir.c_str(), &st) != 0) return {};
        const std::lock_guard<std::mutex> lock(mutex_);
        const auto [it, first] = by_folder_.try_emplace({st.st_dev, st.st_ino});
        if (first) it->second = scan(dir);
        std::vector<std::string> taken;
        std::erase_if(it->second, [&](const std::string& name) {
            // The PID.XXXXXX the scan checked starts where `prefix` ends.
            const bool ours = name.starts_with(prefix) && name.rfind(".tmp.") + 5 == prefix.size();
            if (ours) taken.push_back(name);
            return ours;
        });
        return taken;
    }

private:
    static std::vector<std::string> scan(const std::filesystem::path& dir) {
        std::vector<std::string> names;
        DIR* d = opendir(dir.c_str());
        if (!d) return names;
        while (const dirent* e = readdir(d)) {
            const std::string_view name(e->d_name);
            const std::size_t tmp = name.rfind(".tmp.");
            if (name.starts_with('.') && tmp != std::string_view::npos && tmp > 0 &&
                writer_is_gone(name.substr(tmp + 5)))
                names.emplace_back(name);
        }
        closedir(d);
        return names;
    }

    std::mutex mutex_;
    std::map<std::pair<dev_t, ino_t>, std::vector<std::string>> by_folder_;
};

// Removes the temporaries named `prefix`PID.XXXXXX in `dir` that a killed writer left: its
// process is gone and nobody holds the file's lock (a writer locks its temporary while it has
// it open; the kernel drops the lock when the writer dies, however it dies). The lock covers a
// writer in another PID namespace whose number is free here; the PID covers the moment between
// a writer's close and its rename. Best effort: a temporary that cannot be removed stays, and
// the write goes on.
void remove_stale_temporaries(const std::filesystem::path& dir, const std::string& prefix) {
    static StaleTemporaries stale;
    for (const std::string& name : stale.take(dir, prefix)) {
        const std::filesystem::path path = dir / name;
        const int fd = open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
        if (fd < 0) continue;
        struct stat st {};
        if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && flock(fd, LOCK_EX | LOCK_NB) == 0)
            unlink(path.c_str());
        close(fd);
    }
}

}  // namespace

ByteSink::~ByteSink() {
    abandon();
}

bool ByteSink::open_file(const std::filesystem::path& path) {
    target_ = path;
    std::filesystem::path dir = path.parent_path();
    if (dir.empty()) dir = ".";
    // The writer's PID in the name tells the next writer of `path` whether it is stale.
    std::string prefix = ".";
    prefix += path.filename().string();
    prefix += ".tmp.";
    remove_stale_temporaries(dir, prefix);
    std::string leaf = prefix + std::to_string(getpid()) + ".";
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
    // Held until the file is closed: another writer's clean-up leaves a locked temporary alone.
    flock(fd, LOCK_EX | LOCK_NB);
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
    step("created");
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
    step("wrote");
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
    if (ok()) step("closed");
    if (ok() && std::rename(temp_.c_str(), target_.c_str()) != 0)
        fail(target_.string() + ": cannot rename " + temp_.string() + ": " + system_reason());
    if (!ok()) {
        std::remove(temp_.c_str());
        temp_.clear();
        return false;
    }
    temp_.clear();
    step("renamed");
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
