// Independent readers for the legacy-format tests: the sample files folder, external decoders
// run under a timeout, a PNM/PAM reader for what they print, and pixel comparisons that leave
// actual and expected images in the build folder when they fail.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "framebuffers/typed_image.h"
#include "output/byte_sink.h"
#include "output/formats/format.h"
#include "tests/output/images.h"
#include "tests/support/test_support.h"

namespace fbtrace::test {

/// ../shared/samples beside the repository (FBTRACE_SAMPLES_DIR); never copied into it.
inline std::filesystem::path samples_dir() {
    return FBTRACE_SAMPLES_DIR;
}

/// Skips the test when the samples folder is absent (a clone outside the shared workspace).
#define FB_REQUIRE_SAMPLES()                                                                \
    do {                                                                                    \
        if (!std::filesystem::is_directory(::fbtrace::test::samples_dir()))                 \
            GTEST_SKIP() << "sample files not found at " << ::fbtrace::test::samples_dir(); \
    } while (0)

/// Skips the test when an external decoder is not installed (tools/setup installs them).
#define FB_REQUIRE_TOOL(tool)                                                           \
    do {                                                                                \
        if (!::fbtrace::test::has_tool(tool))                                           \
            GTEST_SKIP() << tool << " is not installed (tools/setup test installs it)"; \
    } while (0)

inline bool has_tool(const std::string& name) {
    return run("command -v " + shell_quote(name)).exit_code == 0;
}

/// Runs a shell command line of external decoders (redirections included) with a 60-second
/// timeout (OpenImageIO 2.4.7 can hang on RLA-family headers); exit code 124: it timed out.
inline RunResult run_decoder(const std::string& command) {
    return run("timeout 60 sh -c " + shell_quote(command));
}

inline std::string q(const std::filesystem::path& p) {
    return shell_quote(p.string());
}

inline void write_bytes(const std::filesystem::path& p, const std::vector<std::uint8_t>& bytes) {
    std::ofstream out(p, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
}

/// A decoded PNM or PAM image: `depth` samples a pixel, rows from the top.
struct Pnm {
    int width = 0, height = 0, depth = 0, maxval = 0;
    std::vector<std::uint32_t> samples;
    std::uint32_t at(int x, int row, int c) const {
        return samples[(static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                        static_cast<std::size_t>(x)) *
                           static_cast<std::size_t>(depth) +
                       static_cast<std::size_t>(c)];
    }
};

/// Reads P5, P6 or P7 (8 or 16 bits a sample); nullopt if the file is not one.
inline std::optional<Pnm> read_pnm(const std::filesystem::path& p) {
    const std::vector<std::uint8_t> b = read_bytes(p);
    std::size_t at = 0;
    const auto token = [&]() {
        std::string t;
        while (at < b.size()) {
            if (b[at] == '#') {
                while (at < b.size() && b[at] != '\n')
                    ++at;
            } else if (std::isspace(b[at])) {
                if (!t.empty()) break;
                ++at;
            } else {
                t += static_cast<char>(b[at++]);
            }
        }
        return t;
    };
    Pnm img;
    const std::string magic = token();
    if (magic == "P5" || magic == "P6") {
        img.depth = magic == "P5" ? 1 : 3;
        img.width = std::stoi(token());
        img.height = std::stoi(token());
        img.maxval = std::stoi(token());
    } else if (magic == "P7") {
        for (std::string t = token(); t != "ENDHDR" && !t.empty(); t = token()) {
            if (t == "WIDTH") img.width = std::stoi(token());
            if (t == "HEIGHT") img.height = std::stoi(token());
            if (t == "DEPTH") img.depth = std::stoi(token());
            if (t == "MAXVAL") img.maxval = std::stoi(token());
            if (t == "TUPLTYPE") token();
        }
    } else {
        return std::nullopt;
    }
    ++at;  // the single whitespace before the samples
    const std::size_t n = static_cast<std::size_t>(img.width) *
                          static_cast<std::size_t>(img.height) *
                          static_cast<std::size_t>(img.depth);
    const std::size_t size = img.maxval > 255 ? 2 : 1;
    if (img.width <= 0 || img.height <= 0 || b.size() < at + n * size) return std::nullopt;
    img.samples.resize(n);
    for (std::size_t i = 0; i < n; ++i)
        img.samples[i] = size == 2
                             ? static_cast<std::uint32_t>(b[at + 2 * i] << 8 | b[at + 2 * i + 1])
                             : b[at + i];
    return img;
}

/// Decodes a PNG with netpbm's pngtopam (no premultiplication): always RGB_ALPHA.
inline std::optional<Pnm> read_png(const std::filesystem::path& png, const TempDir& dir) {
    const std::filesystem::path out = dir / "png.pam";
    const RunResult r = run_decoder("pngtopam -alphapam " + q(png) + " > " + q(out));
    if (r.exit_code != 0) return std::nullopt;
    return read_pnm(out);
}

/// Decodes `file` with OpenImageIO (under the timeout): channels `channels` ("R,G,B" or "A")
/// of the pixel data window at 8 or 16 bits, by way of a PNG read back with netpbm's pngtopam
/// (OpenImageIO 2.4.7 writes 16-bit PNM wrongly). Without alpha in the PNG, nothing is
/// premultiplied or divided.
inline std::optional<Pnm> oiio_decode(const std::filesystem::path& file,
                                      const std::string& channels, bool wide, const TempDir& dir) {
    const std::filesystem::path png = dir / "oiio.png", pnm = dir / "oiio.pnm";
    const RunResult r = run_decoder("oiiotool " + q(file) + " --fullpixels --ch " + channels +
                                    " -d " + (wide ? "uint16" : "uint8") + " -o " + q(png) +
                                    " && pngtopam " + q(png) + " > " + q(pnm));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    if (r.exit_code != 0) return std::nullopt;
    return read_pnm(pnm);
}

/// Writes `image`'s components as a PAM (rows from the top), for failure reports.
inline void write_pam(const std::filesystem::path& p, const fb::TypedImage& image) {
    const int n = image.components();
    const bool wide = image.component() == fb::ComponentType::kU16;
    std::ostringstream h;
    h << "P7\nWIDTH " << image.width << "\nHEIGHT " << image.height << "\nDEPTH " << n
      << "\nMAXVAL " << (wide ? 65535 : 255) << "\nTUPLTYPE "
      << (n == 4   ? "RGB_ALPHA"
          : n == 3 ? "RGB"
                   : "GRAYSCALE")
      << "\nENDHDR\n";
    std::string s = h.str();
    for (int y = image.height - 1; y >= 0; --y)
        for (int x = 0; x < image.width; ++x)
            for (int c = 0; c < n; ++c) {
                const std::uint32_t v = image.uint_at(x, y, c);
                if (wide) s += static_cast<char>(v >> 8);
                s += static_cast<char>(v);
            }
    write_text(p, s);
}

/// A Pnm as a TypedImage of `like`'s type (rows bottom-up), scaling samples to its bits.
inline fb::TypedImage as_image(const Pnm& p, const fb::TypedImage& like) {
    fb::TypedImage im;
    im.allocate(like.type, p.width, p.height);
    const std::uint32_t max = like.component() == fb::ComponentType::kU16 ? 65535 : 255;
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x)
            for (int c = 0; c < im.components() && c < p.depth; ++c)
                im.set_uint(x, y, c,
                            (p.at(x, p.height - 1 - y, c) * max +
                             static_cast<std::uint32_t>(p.maxval) / 2) /
                                static_cast<std::uint32_t>(p.maxval));
    return im;
}

/// Compares components [first, first + count) of `actual` with `expected`'s samples
/// [0, count): every value within `tolerance` (same scale after scaling `expected` to
/// `actual`'s bits). On failure writes both as PAM files to build/tests/failures/<name>-*.pam.
inline ::testing::AssertionResult same_pixels(const fb::TypedImage& actual, const Pnm& expected,
                                              int first, int count, std::uint32_t tolerance,
                                              const std::string& name) {
    if (actual.width != expected.width || actual.height != expected.height)
        return ::testing::AssertionFailure()
               << name << ": " << actual.width << " x " << actual.height << ", expected "
               << expected.width << " x " << expected.height;
    const fb::TypedImage want = as_image(expected, actual);
    std::size_t bad = 0;
    std::string first_bad;
    for (int y = 0; y < actual.height; ++y)
        for (int x = 0; x < actual.width; ++x)
            for (int c = 0; c < count; ++c) {
                const std::uint32_t a = actual.uint_at(x, y, first + c);
                const std::uint32_t e = want.uint_at(x, y, c);
                if ((a > e ? a - e : e - a) <= tolerance) continue;
                if (bad++ == 0)
                    first_bad = "pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                                ") component " + std::to_string(first + c) + ": " +
                                std::to_string(a) + ", expected " + std::to_string(e);
            }
    if (bad == 0) return ::testing::AssertionSuccess();
    const std::filesystem::path dir = binary_dir() / "tests" / "failures";
    std::filesystem::create_directories(dir);
    write_pam(dir / (name + "-actual.pam"), actual);
    write_pam(dir / (name + "-expected.pam"), want);
    return ::testing::AssertionFailure()
           << name << ": " << bad << " values differ by more than " << tolerance << "; first "
           << first_bad << " (images in " << dir.string() << ")";
}

/// Writes `image` with the registry's writer for `keyword`; empty on failure (with a test
/// failure naming the sink's error).
inline std::vector<std::uint8_t> encode(std::string_view keyword, const fb::TypedImage& image) {
    const output::FormatDesc* f = output::find_format(keyword);
    output::ByteSink sink;
    const bool ok = f && f->write(image, {}, sink);
    EXPECT_TRUE(ok) << keyword << ": " << sink.error();
    return ok ? sink.bytes() : std::vector<std::uint8_t>{};
}

/// Reads `bytes` with the registry's reader for `keyword`; a test failure names the error.
inline std::optional<fb::TypedImage> decode(std::string_view keyword,
                                            const std::vector<std::uint8_t>& bytes,
                                            const std::string& path = "mem") {
    std::string error;
    std::optional<fb::TypedImage> im = output::find_format(keyword)->read(bytes, path, error);
    EXPECT_TRUE(im) << error;
    return im;
}

/// A byte-exact golden: our writer turns `image` into `expected`, and our reader turns
/// `expected` back into `image`.
inline void expect_golden(std::string_view keyword, const fb::TypedImage& image,
                          const std::vector<std::uint8_t>& expected) {
    EXPECT_EQ(encode(keyword, image), expected) << keyword;
    const std::optional<fb::TypedImage> back = decode(keyword, expected);
    ASSERT_TRUE(back) << keyword;
    EXPECT_EQ(back->type, image.type) << keyword;
    EXPECT_EQ(back->width, image.width) << keyword;
    EXPECT_EQ(back->bytes, image.bytes) << keyword;
}

/// An image whose every pixel is `pixel`'s components.
inline fb::TypedImage filled(fb::DataTypeId t, int w, int h,
                             const std::vector<std::uint32_t>& pixel) {
    fb::TypedImage im;
    im.allocate(t, w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < im.components(); ++c)
                im.set_uint(x, y, c, pixel.at(static_cast<std::size_t>(c)));
    return im;
}

/// What a run-length writer must get right, w x h of type `t`: every third row a ramp, the rows
/// after them long runs of the largest value then of 0x0102 (0x02 for 8 bits), the rest noise.
inline fb::TypedImage busy_image(fb::DataTypeId t, int w, int h, std::uint32_t seed) {
    fb::TypedImage im = sample_image(t, w, h, seed);
    const std::uint32_t max = im.component() == fb::ComponentType::kU16 ? 65535 : 255;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < im.components(); ++c) {
                const std::uint32_t ramp =
                    (static_cast<std::uint32_t>(x) * 37 + 5 * static_cast<std::uint32_t>(c)) %
                    (max + 1);
                if (y % 3 == 0) im.set_uint(x, y, c, ramp);
                if (y % 3 == 1) im.set_uint(x, y, c, x < w * 2 / 3 ? max : 0x0102 & max);
            }
    return im;
}

/// A one-row image of `t` whose component c is edge_row(c).
inline fb::TypedImage edge_image(fb::DataTypeId t);

/// Component c of the edge-case rows used by the goldens: one row of runs of 1, 2, 127, 128,
/// 129 and 300 equal values, then alternating values, so every packet-length boundary shows.
inline std::vector<std::uint32_t> edge_row(int c, std::uint32_t scale = 1) {
    std::vector<std::uint32_t> row;
    const int lengths[] = {1, 2, 127, 128, 129, 300};
    std::uint32_t v = 10;
    for (int n : lengths) {
        row.insert(row.end(), static_cast<std::size_t>(n),
                   (v + 7u * static_cast<std::uint32_t>(c)) * scale);
        v += 20;
    }
    for (int i = 0; i < 6; ++i)
        row.push_back(((i % 2 ? 200u : 201u) + static_cast<std::uint32_t>(c)) * scale);
    return row;
}

inline fb::TypedImage edge_image(fb::DataTypeId t) {
    const int w = static_cast<int>(edge_row(0).size());
    fb::TypedImage im;
    im.allocate(t, w, 1);
    for (int c = 0; c < im.components(); ++c) {
        const std::vector<std::uint32_t> row = edge_row(c);
        for (int x = 0; x < w; ++x)
            im.set_uint(x, 0, c, row[static_cast<std::size_t>(x)]);
    }
    return im;
}

}  // namespace fbtrace::test
