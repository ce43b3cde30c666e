// Reading a whole text file with a reason on failure (scene files, includes, OBJ meshes).
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace fbtrace::render {

/// The file's bytes, or nullopt with `reason` set to the system's explanation.
std::optional<std::string> read_text_file(const std::filesystem::path& path, std::string& reason);

/// A regular file's bytes mapped read-only: big meshes are parsed where the page cache holds
/// them, without a zero-filled buffer and a copy.
class MappedText {
  public:
    /// The mapping of `path`; nullopt when it cannot be mapped (then read_text_file says why).
    static std::optional<MappedText> map(const std::filesystem::path& path);
    MappedText(MappedText&& other) noexcept;
    MappedText& operator=(MappedText&&) = delete;
    MappedText(const MappedText&) = delete;
    ~MappedText();
    /// The bytes.
    std::string_view text() const { return {data_, size_}; }

  private:
    MappedText(const char* data, std::size_t size) : data_(data), size_(size) {}
    const char* data_ = nullptr;
    std::size_t size_ = 0;
};

}  // namespace fbtrace::render
