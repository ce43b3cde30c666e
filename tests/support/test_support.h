// Helpers shared by the test binaries: temporary folders, file reading, running tools.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fbtrace::test {

/// The repository root and the build folder.
std::filesystem::path source_dir();
std::filesystem::path binary_dir();

/// A fresh empty folder under the system's temporary folder, removed when destroyed.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

private:
    std::filesystem::path path_;
};

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& p);
std::string read_text(const std::filesystem::path& p);
void write_text(const std::filesystem::path& p, const std::string& text);

/// Result of running a command through the shell.
struct RunResult {
    int exit_code = -1;
    std::string out;  // stdout
    std::string err;  // stderr
};
/// Runs `command` with /bin/sh, capturing stdout and stderr.
RunResult run(const std::string& command);

/// Quotes a path for the shell.
std::string shell_quote(const std::string& s);

}  // namespace fbtrace::test
