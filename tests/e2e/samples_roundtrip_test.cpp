// Issue 7, acceptance 2: every image file in ../shared/samples (written by other software) goes
// through build/fbconvert to OpenEXR and back to its own format, and build/fbdiff finds no
// difference between the original and the copy. One ctest test per file, so they run in
// parallel; the whole set skips when the samples folder is not beside the repository.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/test_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;

const fs::path kSamples = FBTRACE_SAMPLES_DIR;

/// The extensions of image files in the samples (lower case); the rest are notes and JSON.
const std::vector<std::string> kImageExtensions = {".png", ".tga", ".rla", ".pic", ".bmp",
                                                   ".rgb", ".iff", ".sgi", ".hdr"};

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

/// Every sample image, relative to the samples folder, sorted (empty without the folder).
std::vector<std::string> sample_files() {
    std::vector<std::string> files;
    std::error_code ec;
    if (!fs::is_directory(kSamples, ec)) return files;
    for (const auto& e : fs::recursive_directory_iterator(kSamples, ec)) {
        if (!e.is_regular_file()) continue;
        const std::string ext = lower(e.path().extension().string());
        if (std::find(kImageExtensions.begin(), kImageExtensions.end(), ext) !=
            kImageExtensions.end())
            files.push_back(fs::relative(e.path(), kSamples).generic_string());
    }
    std::sort(files.begin(), files.end());
    return files;
}

std::string tool(const std::string& name) {
    return test::shell_quote((test::binary_dir() / name).string());
}

class SampleRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(SampleRoundTrip, ToExrAndBackIsLossless) {
    const fs::path original = kSamples / GetParam();
    test::TempDir dir;
    const fs::path exr = dir / "copy.exr";
    // Back to the format of the original: the same extension (fbconvert picks the format by it).
    const fs::path back = dir / ("back" + lower(original.extension().string()));

    const auto to_exr = test::run(tool("fbconvert") + " " + test::shell_quote(original.string()) +
                                  " " + test::shell_quote(exr.string()));
    ASSERT_EQ(to_exr.exit_code, 0) << to_exr.err;
    const auto to_own = test::run(tool("fbconvert") + " " + test::shell_quote(exr.string()) + " " +
                                  test::shell_quote(back.string()));
    ASSERT_EQ(to_own.exit_code, 0) << to_own.err;

    const auto diff = test::run(tool("fbdiff") + " " + test::shell_quote(original.string()) + " " +
                                test::shell_quote(back.string()));
    EXPECT_EQ(diff.exit_code, 0) << diff.out << diff.err;
    // Zero difference, not merely within a threshold: every channel row reads max |diff| 0.
    std::istringstream rows(diff.out);
    std::string line;
    int channels = 0;
    std::getline(rows, line);  // the header
    while (std::getline(rows, line)) {
        std::istringstream fields(line);
        std::string channel, max_abs;
        if (!(fields >> channel >> max_abs)) continue;
        ++channels;
        EXPECT_EQ(max_abs, "0") << "channel " << channel << " of " << GetParam() << ":\n"
                                << diff.out;
    }
    EXPECT_GT(channels, 0) << diff.out;

    // And the copy is the same kind of file: format, size, data type and channels as fbinfo
    // states them for the original's first image (the colour layer of a file that holds
    // several, as iff with depth: fbconvert converts that one).
    const auto info = test::run(tool("fbinfo") + " " + test::shell_quote(original.string()) + " " +
                                test::shell_quote(back.string()));
    ASSERT_EQ(info.exit_code, 0) << info.err;
    std::vector<std::string> facts[2];
    int file = -1;
    std::istringstream info_lines(info.out);
    while (std::getline(info_lines, line)) {
        if (!line.empty() && line[0] != ' ') ++file;
        const std::string fact = line.substr(std::min(line.find_first_not_of(' '), line.size()));
        for (const char* key : {"format ", "resolution ", "type ", "components "})
            if (file >= 0 && file < 2 && fact.starts_with(key) &&
                std::none_of(facts[file].begin(), facts[file].end(),
                             [&](const std::string& f) { return f.starts_with(key); }))
                facts[file].push_back(fact);
    }
    EXPECT_EQ(facts[0].size(), 4u) << info.out;
    EXPECT_EQ(facts[0], facts[1]) << info.out;
}

/// A test name from a path: letters and digits kept, everything else an underscore.
std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
    std::string name = info.param;
    for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return name;
}

INSTANTIATE_TEST_SUITE_P(Samples, SampleRoundTrip, ::testing::ValuesIn(sample_files()), test_name);
// Without the samples folder the suite has no instances; the test below then says so, as a
// skip, or as a failure under FBTRACE_REQUIRE_ALL=1, so the suite cannot vanish unnoticed.
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SampleRoundTrip);

TEST(SampleRoundTripSet, CoversTheSampleFolder) {
    if (!fs::is_directory(kSamples))
        FB_MISSING("the sample files folder " << kSamples << ": SampleRoundTrip has no instances");
    ASSERT_FALSE(sample_files().empty()) << kSamples << " holds no sample image";
    // Every format the manifest lists for these samples is in the set.
    const auto files = sample_files();
    for (const std::string ext : {".rla", ".pic", ".iff", ".rgb", ".sgi", ".tga", ".hdr", ".bmp"}) {
        EXPECT_TRUE(std::any_of(files.begin(), files.end(), [&](const std::string& f) {
            return lower(f).ends_with(ext);
        })) << ext;
    }
}

}  // namespace
}  // namespace fbtrace
