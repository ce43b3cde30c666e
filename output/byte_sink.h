// ByteSink: checked big/little-endian puts into memory or into a file written atomically
// (temporary name in the target folder, renamed on commit; docs/reliability.md, "Faults").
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

    /// Opens a temporary file next to `path` (".LEAF.tmp.PID.XXXXXX", locked while open);
    /// commit() renames it to `path`. Temporaries of `path` that a dead writer left are removed
    /// first. On failure, ok() is false and error() names the path, the operation and the
    /// system's reason.
    bool open_file(const std::filesystem::path& path);

    /// Called after each step of a file sink: "created", "wrote", "closed", "renamed" (the
    /// fault tests' points, output/fault_point.h). A plain function pointer in the object, so
    /// the copy of this code in libfbtrace_oiio.so calls the executable's hook.
    using StepHook = void (*)(const char* step, const std::filesystem::path& target);
    void set_step_hook(StepHook hook) { hook_ = hook; }

    // The small puts are inline: writers call them per value, and a call per byte into
    // another translation unit cost more than the encoding (issue 13).
    void put_u8(std::uint8_t v) {
        buffer_.push_back(v);
        flush_if_needed();
    }
    void put_u16_be(std::uint16_t v) {
        std::uint8_t* out = extend(2);
        out[0] = static_cast<std::uint8_t>(v >> 8);
        out[1] = static_cast<std::uint8_t>(v);
    }
    void put_u16_le(std::uint16_t v) {
        std::uint8_t* out = extend(2);
        out[0] = static_cast<std::uint8_t>(v);
        out[1] = static_cast<std::uint8_t>(v >> 8);
    }
    void put_u32_be(std::uint32_t v) {
        std::uint8_t* out = extend(4);
        for (int i = 0; i < 4; ++i)
            out[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
    }
    void put_u32_le(std::uint32_t v) {
        std::uint8_t* out = extend(4);
        for (int i = 0; i < 4; ++i)
            out[i] = static_cast<std::uint8_t>(v >> (8 * i));
    }
    /// Appends `n` bytes for the caller to fill in place (whole rows without a call per
    /// byte); the pointer is valid until the next put.
    std::uint8_t* extend(std::size_t n) {
        flush_if_needed();
        const std::size_t at = buffer_.size();
        buffer_.resize(at + n);
        return buffer_.data() + at;
    }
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
    static constexpr std::size_t kFlushSize = std::size_t{1} << 20;
    void flush_if_needed() {
        if (file_ && buffer_.size() >= kFlushSize) flush();
    }
    bool flush();
    void step(const char* name) const {
        if (hook_) hook_(name, target_);
    }

    std::vector<std::uint8_t> buffer_;
    std::size_t flushed_ = 0;
    std::FILE* file_ = nullptr;
    std::filesystem::path target_;
    std::filesystem::path temp_;
    std::string error_;
    StepHook hook_ = nullptr;
};

}  // namespace fbtrace::output
