// ByteSink: checked big/little-endian puts into memory or into a file written atomically
// (temporary name in the target folder, renamed on commit).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace fbtrace::output {

/// Collects bytes; flushes to a file when bound to one. The first failure sticks: later puts
/// are ignored and ok() stays false, so a writer may check once at the end.
class ByteSink {
  public:
    /// A sink that keeps everything in memory (tests, goldens, in-memory conversion).
    ByteSink() = default;
    ~ByteSink();
    ByteSink(const ByteSink&) = delete;
    ByteSink& operator=(const ByteSink&) = delete;

    /// Opens a temporary file next to `path`; commit() renames it to `path`. On failure,
    /// ok() is false and error() names the path, the operation and the system's reason.
    bool open_file(const std::filesystem::path& path);

    void put_u8(std::uint8_t v);
    void put_u16_be(std::uint16_t v);
    void put_u16_le(std::uint16_t v);
    void put_u32_be(std::uint32_t v);
    void put_u32_le(std::uint32_t v);
    void put_f32_be(float v);
    void put_bytes(std::span<const std::uint8_t> bytes);
    void put_bytes(const void* data, std::size_t n);
    void put_zeros(std::size_t n);

    /// Bytes written so far (including flushed ones).
    std::size_t size() const { return flushed_ + buffer_.size(); }
    bool ok() const { return error_.empty(); }
    const std::string& error() const { return error_; }
    /// Marks the sink failed with `message` (writers report their own checks this way).
    void fail(std::string message);

    /// Memory sinks: everything written.
    const std::vector<std::uint8_t>& bytes() const { return buffer_; }

    /// File sinks: flushes, closes and renames onto the target. False (and the temporary
    /// removed) on any failure; the target is then untouched.
    bool commit();
    /// File sinks: removes the temporary file; the target is untouched.
    void abandon();

  private:
    void flush_if_needed();
    bool flush();

    std::vector<std::uint8_t> buffer_;
    std::size_t flushed_ = 0;
    std::FILE* file_ = nullptr;
    std::filesystem::path target_;
    std::filesystem::path temp_;
    std::string error_;
};

}  // namespace fbtrace::output
