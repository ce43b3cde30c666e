// Independent readers for the format tests, one header for all of them: the sample files
// folder, external decoders (Debian programs: Pillow, ImageMagick, ffmpeg, netpbm, pfstools,
// OpenImageIO, OpenEXR's exrheader) run under one timeout, PNM/PAM/PFM parsers for what they
// print, and pixel comparisons that leave actual and expected images in the build folder when
// they fail.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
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

/// Skips the test when the samples folder is absent (a clone outside the shared workspace);
/// fails it under FBTRACE_REQUIRE_ALL=1.
#define FB_REQUIRE_SAMPLES()                                                          \
    do {                                                                              \
        if (!std::filesystem::is_directory(::fbtrace::test::samples_dir()))           \
            FB_MISSING("the sample files folder " << ::fbtrace::test::samples_dir()); \
    } while (0)

/// Skips the test when an external decoder is not installed (tools/setup installs them);
/// fails it under FBTRACE_REQUIRE_ALL=1.
#define FB_REQUIRE_TOOL(tool)                                                        \
    do {                                                                             \
        if (!::fbtrace::test::has_tool(tool))                                        \
            FB_MISSING("the decoder " << tool << " (tools/setup test installs it)"); \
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

// Decoders of other software for the modern formats: Pillow, ImageMagick, ffmpeg, netpbm,
// pfstools, OpenImageIO's Python module and OpenEXR's exrheader, parsed from PAM/PPM/PFM or text.

/// Pixels as another decoder returned them: rows top to bottom, components interleaved.
struct Decoded {
    int width = 0;
    int height = 0;
    int depth = 0;
    double maxval = 1;  // 255, 65535 for PAM/PPM; 1 for float maps
    std::vector<double> v;
    double at(int x, int row, int c) const {
        return v[(static_cast<std::size_t>(row) * width + x) * depth + c];
    }
};

/// Parses binary P5, P6 or P7 (PAM), maxval up to 65535 (two bytes big-endian above 255).
inline std::optional<Decoded> parse_pnm(const std::string& s) {
    std::istringstream in(s);
    std::string magic;
    in >> magic;
    Decoded d;
    if (magic == "P7") {
        std::string key;
        while (in >> key && key != "ENDHDR") {
            if (key == "WIDTH")
                in >> d.width;
            else if (key == "HEIGHT")
                in >> d.height;
            else if (key == "DEPTH")
                in >> d.depth;
            else if (key == "MAXVAL")
                in >> d.maxval;
            else
                std::getline(in, key);
        }
    } else if (magic == "P6" || magic == "P5") {
        in >> d.width >> d.height >> d.maxval;
        d.depth = magic == "P6" ? 3 : 1;
    } else {
        return std::nullopt;
    }
    in.get();  // the single whitespace before the raster
    const std::size_t n = static_cast<std::size_t>(d.width) * d.height * d.depth;
    const int bytes = d.maxval > 255 ? 2 : 1;
    const std::size_t at = static_cast<std::size_t>(in.tellg());
    if (d.width <= 0 || s.size() < at + n * bytes) return std::nullopt;
    for (std::size_t i = 0; i < n; ++i) {
        const auto* p = reinterpret_cast<const unsigned char*>(s.data() + at + i * bytes);
        d.v.push_back(bytes == 2 ? p[0] * 256 + p[1] : p[0]);
    }
    return d;
}

/// Parses a PFM (PF colour, Pf grey), rows stored bottom to top, turned top to bottom.
inline std::optional<Decoded> parse_pfm(const std::string& s) {
    std::istringstream in(s);
    std::string magic;
    double scale = 0;
    Decoded d;
    in >> magic >> d.width >> d.height >> scale;
    in.get();
    d.depth = magic == "PF" ? 3 : 1;
    const std::size_t n = static_cast<std::size_t>(d.width) * d.height * d.depth;
    const std::size_t at = static_cast<std::size_t>(in.tellg());
    if ((magic != "PF" && magic != "Pf") || scale >= 0 || s.size() < at + 4 * n)
        return std::nullopt;
    d.v.resize(n);
    const std::size_t row = static_cast<std::size_t>(d.width) * d.depth;
    for (std::size_t i = 0; i < n; ++i) {
        float f;
        std::memcpy(&f, s.data() + at + 4 * i, 4);
        const std::size_t r = i / row, k = i % row;
        d.v[(static_cast<std::size_t>(d.height) - 1 - r) * row + k] = f;
    }
    return d;
}

/// Pillow's decode of `file` (palette and grey images as RGB), as PAM.
inline std::optional<Decoded> pillow(const std::string& file) {
    const std::string script =
        "import sys\n"
        "from PIL import Image\n"
        "im = Image.open(sys.argv[1]); im.load()\n"
        "if im.mode in ('P', 'L', '1'): im = im.convert('RGB')\n"
        "b = im.tobytes()\n"
        "sys.stdout.buffer.write(b'P7\\nWIDTH %d\\nHEIGHT %d\\nDEPTH %d\\nMAXVAL 255\\nENDHDR\\n' "
        "% "
        "(im.width, im.height, len(im.getbands())) + b)\n";
    const RunResult r =
        run_decoder("/usr/bin/python3 -c " + shell_quote(script) + " " + shell_quote(file));
    EXPECT_EQ(r.exit_code, 0) << "Pillow: " << r.err << " (tools/setup test installs it)";
    return parse_pnm(r.out);
}

/// ImageMagick 6's decode (`/usr/bin/convert`: /usr/local/bin may be a stand-in) as PAM.
inline std::optional<Decoded> imagemagick(const std::string& file, int depth) {
    const RunResult r = run_decoder("/usr/bin/convert " + shell_quote(file) + " -depth " +
                                    std::to_string(depth) + " pam:-");
    EXPECT_EQ(r.exit_code, 0) << "ImageMagick: " << r.err;
    return parse_pnm(r.out);
}

/// ffmpeg's decode as PAM.
inline std::optional<Decoded> ffmpeg(const std::string& file) {
    const RunResult r = run_decoder("ffmpeg -nostdin -v error -i " + shell_quote(file) +
                                    " -f image2pipe -vcodec pam -");
    EXPECT_EQ(r.exit_code, 0) << "ffmpeg: " << r.err;
    return parse_pnm(r.out);
}

/// netpbm's decode of a PPM (ppmtoppm re-reads and re-writes it).
inline std::optional<Decoded> netpbm(const std::string& file) {
    const RunResult r = run_decoder("ppmtoppm < " + shell_quote(file));
    EXPECT_EQ(r.exit_code, 0) << "netpbm: " << r.err;
    return parse_pnm(r.out);
}

/// pfstools' decode (pfsin: Radiance HDR, float TIFF) as floats, via a PFM.
inline std::optional<Decoded> pfstools(const std::string& file, const std::string& pfm) {
    const RunResult r = run_decoder(
        "sh -c " + shell_quote("pfsin " + shell_quote(file) + " | pfsout " + shell_quote(pfm)));
    EXPECT_EQ(r.exit_code, 0) << "pfstools: " << r.err;
    return parse_pfm(read_text(pfm));
}

/// Compares an integer image of ours with a decoder's pixels, value by value (scaled when the
/// decoder used another maxval); at most `tolerance` apart. Reports the first difference.
inline void expect_same_pixels(const fb::TypedImage& ours, const Decoded& d, int components,
                               double tolerance, const std::string& who) {
    ASSERT_EQ(d.width, ours.width) << who;
    ASSERT_EQ(d.height, ours.height) << who;
    ASSERT_GE(d.depth, components) << who;
    const double max = ours.component() == fb::ComponentType::kU8 ? 255 : 65535;
    int reported = 0;
    for (int row = 0; row < d.height; ++row)
        for (int x = 0; x < d.width; ++x)
            for (int c = 0; c < components; ++c) {
                const double mine = ours.uint_at(x, ours.height - 1 - row, c);
                const double theirs = d.at(x, row, c) * max / d.maxval;
                if (std::abs(mine - theirs) > tolerance && reported++ < 3)
                    ADD_FAILURE() << who << ": pixel (" << x << ", row " << row << " from the top)"
                                  << " component " << c << ": ours " << mine << ", theirs "
                                  << theirs;
            }
}

/// As above for a decoder's result, which must exist.
inline void expect_same_pixels(const fb::TypedImage& ours, const std::optional<Decoded>& d,
                               int components, double tolerance, const std::string& who) {
    ASSERT_TRUE(d) << who << " gave no image";
    expect_same_pixels(ours, *d, components, tolerance, who);
}

}  // namespace fbtrace::test
