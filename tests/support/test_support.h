// Helpers shared by the test binaries: temporary folders, file reading, running tools.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "framebuffers/typed_image.h"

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

/// True when the environment says FBTRACE_REQUIRE_ALL=1 (`.ci/run` does): then a missing
/// samples folder, decoder program or parameter set fails its test instead of skipping it.
bool require_all();

/// Skips the current test because `what` is missing, printed as ctest's "Skipped" with the
/// reason; under FBTRACE_REQUIRE_ALL=1 fails it instead, naming what is missing.
#define FB_MISSING(what)                                                                      \
    do {                                                                                      \
        if (::fbtrace::test::require_all())                                                   \
            FAIL() << "missing: " << what << " (FBTRACE_REQUIRE_ALL=1 makes this a failure)"; \
        GTEST_SKIP() << "missing: " << what;                                                  \
    } while (0)

/// A deterministic image of `type` whose every value a lossless format must keep: any 8, 16
/// and 32-bit integers (labels up to 2^32 − 1), finite floats and halves (including
/// subnormals, large and negative values), 0/1 bits, and normalised RGBE pixels (the largest
/// mantissa >= 128, or all zero) so that decoding and re-encoding is exact.
fb::TypedImage sample_image(fb::DataTypeId type, int width, int height, std::uint32_t seed = 1);

}  // namespace fbtrace::test
