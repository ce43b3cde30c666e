// Independent decoders for the format tests: Debian programs (Pillow, ImageMagick, ffmpeg,
// netpbm, pfstools, OpenImageIO's Python module, OpenEXR's exrheader) run under `timeout`,
// their output parsed from PAM/PPM/PFM or text. Header-only: shared by the format tests.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "framebuffers/typed_image.h"
#include "tests/support/test_support.h"

namespace fbtrace::test {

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

/// Runs a decoder command (under a timeout: OpenImageIO and others can hang on bad input).
inline RunResult run_decoder(const std::string& command) {
    return run("timeout 60 " + command);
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
