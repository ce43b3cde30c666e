// RGBE in every 8-bit RGBA format (the seed: "mental ray will also allow storing RGBE data in
// any 8-bit RGBA format, such as SGI RGB"): each format that accepts rgba accepts rgbe, and an
// `output "rgbe"` statement run by the executor stores fbtrace's four RGBE bytes as its R, G, B,
// A, untouched by the format's alpha rule (PNG straight, EXR associated), `premultiply`'s
// division, gamma and dither. Read back by our readers and by independent ones (OpenImageIO,
// Pillow), the bytes decode within RGBE's precision.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "framebuffers/convert.h"
#include "output/executor.h"
#include "output/plan_builder.h"
#include "tests/output/oracle.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;

constexpr int kWidth = 13, kHeight = 5;

/// Premultiplied RGBA samples: zero, tiny (1e-30: exponent byte 29), below RGBE's smallest
/// (1e-33: black), values above 1 up to 1e30, a half-covered pixel and an empty one.
std::vector<float> hdr_values() {
    const std::vector<std::array<float, 4>> fixed = {
        {0, 0, 0, 0},           {0, 0, 0, 1},
        {1e-30f, 5e-31f, 0, 1}, {1e-33f, 0, 0, 1},
        {2.5f, 0.5f, 100, 1},   {65000, 1, 0.001f, 1},
        {1e30f, 1e29f, 3, 1},   {0.3f, 0.2f, 0.1f, 0.5f},
        {1, 1, 1, 1},           {0.25f, 8, 0.75f, 0.25f}};
    std::vector<float> v;
    for (int i = 0; i < kWidth * kHeight; ++i) {
        if (static_cast<std::size_t>(i) < fixed.size()) {
            v.insert(v.end(), fixed[static_cast<std::size_t>(i)].begin(),
                     fixed[static_cast<std::size_t>(i)].end());
            continue;
        }
        const float a = i % 4 == 0 ? 0.5f : 1.0f;
        v.insert(v.end(), {std::pow(10.0f, static_cast<float>(i % 9) - 4.0f) * a,
                           0.37f * static_cast<float>(i % 5) * a,
                           std::pow(2.0f, static_cast<float>(i % 13) - 3.0f) * a, a});
    }
    return v;
}

/// A file name with the format's first extension.
std::string file_name(const FormatDesc& f) {
    return "x." + std::string(f.extensions.empty() ? f.keyword : f.extensions.front());
}

OutputStatement rgbe_statement(const FormatDesc& f) {
    OutputStatement s;
    s.kind = StatementKind::kFile;
    s.type_text = "rgbe";
    s.format = std::string(f.keyword);
    s.file = file_name(f);
    s.loc = {"t.mi", 1, 1};
    return s;
}

/// The formats that take 8-bit rgba and have a reader (map and null excepted).
std::vector<const FormatDesc*> rgba_formats() {
    std::vector<const FormatDesc*> out;
    for (const FormatDesc& f : formats())
        if (accepts(f, T::kRgba) && f.read && f.keyword != "map") out.push_back(&f);
    return out;
}

/// Renders nothing: writes the HDR plane with `output "rgbe"` to every rgba format through
/// validation, the plan and the executor, as fbtrace does after a render.
void write_all(const test::TempDir& dir, const fb::ConvertOptions& convert) {
    std::vector<OutputStatement> statements;
    for (const FormatDesc* f : rgba_formats())
        statements.push_back(rgbe_statement(*f));
    Diagnostics diags;
    std::vector<ResolvedStatement> resolved;
    ASSERT_TRUE(validate_statements(statements, {}, kWidth, kHeight, diags, resolved))
        << diags.format();
    const fb::Plan plan = build_plan(resolved, {}, {});
    fb::FrameBufferSet buffers(plan, kWidth, kHeight);
    fb::Plane* rgba = buffers.find(fb::BufferId::kRgba, fb::Interp::kInterpolate);
    ASSERT_NE(rgba, nullptr);
    const std::vector<float> v = hdr_values();
    std::copy(v.begin(), v.end(), rgba->values.data());
    ExecuteSettings settings;
    settings.outdir = dir.path();
    settings.convert = convert;
    const ExecuteResult r = execute(resolved, buffers, settings, diags);
    ASSERT_TRUE(r.ok) << diags.format();
    ASSERT_EQ(r.written.size(), statements.size());
}

/// fbtrace's RGBE bytes of the plane with these options (the executor's conversion).
fb::TypedImage expected_rgbe(const fb::ConvertOptions& convert) {
    fb::Plane p;
    p.components = 4;
    const std::vector<float> v = hdr_values();
    p.values.assign(v.begin(), v.end());
    std::string error;
    std::optional<fb::TypedImage> im = fb::convert(p, kWidth, kHeight, T::kRgbe, convert, error);
    EXPECT_TRUE(im) << error;
    return im ? *im : fb::TypedImage{};
}

/// Every pixel's bytes decode to the colour (premultiplied, or divided by alpha when
/// `premultiply off`) within RGBE's precision, half a mantissa step: at most 2^-8 of the
/// largest component; black where the largest component is below 1e-32.
void expect_decodes_within_precision(const fb::TypedImage& im, bool premultiplied) {
    const std::vector<float> v = hdr_values();
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const std::size_t i = 4 * (static_cast<std::size_t>(y) * kWidth + x);
            std::uint8_t e[4];
            for (int k = 0; k < 4; ++k)
                e[k] = static_cast<std::uint8_t>(im.uint_at(x, y, k));
            float rgb[3];
            fb::rgbe_decode(e, rgb);
            const float a = v[i + 3];
            const float divide = !premultiplied && a > 0 ? a : 1.0f;
            float want[3], m = 0;
            for (int c = 0; c < 3; ++c) {
                want[c] = v[i + static_cast<std::size_t>(c)] / divide;
                m = std::max(m, want[c]);
            }
            for (int c = 0; c < 3; ++c) {
                if (m < 1e-32f)
                    EXPECT_EQ(rgb[c], 0.0f) << x << " " << y;
                else
                    EXPECT_LE(std::abs(rgb[c] - want[c]), m / 256 * 1.001f)
                        << x << " " << y << " " << c;
            }
        }
}

TEST(Rgbe, EveryFormatThatTakesEightBitRgbaTakesRgbe) {
    std::set<std::string_view> with_reader;
    for (const FormatDesc& f : formats()) {
        if (!accepts(f, T::kRgba)) continue;
        EXPECT_TRUE(accepts(f, T::kRgbe)) << f.keyword;
        if (f.read && f.keyword != "map") with_reader.insert(f.keyword);
    }
    EXPECT_EQ(with_reader, (std::set<std::string_view>{"rla", "rlb", "pic", "rgb", "tif", "tifu",
                                                       "iff", "tga", "ct", "exr", "png"}));
}

TEST(Rgbe, TheFourBytesInEveryFormatWhateverTheConversionOptions) {
    fb::ConvertOptions straight;
    straight.premultiply = false;
    fb::ConvertOptions graded;  // none of these touch RGBE
    graded.gamma = 2.2f;
    graded.dither = true;
    graded.colorclip = fb::ColorClip::kAlpha;
    graded.desaturate = true;
    EXPECT_EQ(expected_rgbe(graded).bytes, expected_rgbe({}).bytes);
    EXPECT_NE(expected_rgbe(straight).bytes, expected_rgbe({}).bytes);  // the division shows
    for (const fb::ConvertOptions& o : {fb::ConvertOptions{}, straight, graded}) {
        SCOPED_TRACE(o.premultiply ? (o.gamma != 1.0f ? "graded" : "default") : "premultiply off");
        test::TempDir dir;
        write_all(dir, o);
        const fb::TypedImage want = expected_rgbe(o);
        expect_decodes_within_precision(want, o.premultiply);
        for (const FormatDesc* f : rgba_formats()) {
            SCOPED_TRACE(std::string(f->keyword));
            const std::filesystem::path p = dir / file_name(*f);
            const std::vector<std::uint8_t> bytes = test::read_bytes(p);
            EXPECT_EQ(detect_format(bytes, p.string())->read, f->read);
            std::string error;
            const std::optional<fb::TypedImage> back = f->read(bytes, p.string(), error);
            ASSERT_TRUE(back) << error;
            // exr's metadata names the type; the others hold RGBA bytes.
            EXPECT_EQ(back->type, f->keyword == "exr" ? T::kRgbe : T::kRgba);
            EXPECT_EQ(back->width, kWidth);
            EXPECT_EQ(back->bytes, want.bytes);
        }
    }
}

// Independent readers see the same four bytes: OpenImageIO (R, G, B and A read apart, so
// that nothing is premultiplied or divided on the way) and netpbm (colour and alpha apart).
TEST(Rgbe, IndependentReadersSeeTheSameBytes) {
    FB_REQUIRE_TOOL("oiiotool");
    FB_REQUIRE_TOOL("pngtopam");
    test::TempDir dir;
    write_all(dir, {});
    const fb::TypedImage want = expected_rgbe({});
    for (const char* format : {"rgb", "rla", "pic", "iff", "exr"}) {
        SCOPED_TRACE(format);
        const std::filesystem::path p = dir / file_name(*find_format(format));
        const auto rgb = test::oiio_decode(p, "R,G,B", false, dir);
        ASSERT_TRUE(rgb);
        EXPECT_TRUE(test::same_pixels(want, *rgb, 0, 3, 0, std::string("rgbe-oiio-") + format));
        const auto a = test::oiio_decode(p, "A", false, dir);
        ASSERT_TRUE(a);
        EXPECT_TRUE(test::same_pixels(want, *a, 3, 1, 0, std::string("rgbe-oiio-a-") + format));
    }
    FB_REQUIRE_TOOL("tifftopnm");
    FB_REQUIRE_TOOL("tgatoppm");
    const std::pair<const char*, const char*> netpbm[] = {{"tga", "tgatoppm -alphaout="},
                                                          {"tif", "tifftopnm -alphaout="},
                                                          {"tifu", "tifftopnm -alphaout="}};
    for (const auto& [format, command] : netpbm) {
        SCOPED_TRACE(format);
        const std::filesystem::path p = dir / file_name(*find_format(format));
        const test::RunResult r = test::run_decoder(command + test::q(dir / "a.pgm") + " " +
                                                    test::q(p) + " > " + test::q(dir / "c.ppm"));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto rgb = test::read_pnm(dir / "c.ppm"), a = test::read_pnm(dir / "a.pgm");
        ASSERT_TRUE(rgb && a);
        EXPECT_TRUE(test::same_pixels(want, *rgb, 0, 3, 0, std::string("rgbe-netpbm-") + format));
        EXPECT_TRUE(test::same_pixels(want, *a, 3, 1, 0, std::string("rgbe-netpbm-a-") + format));
    }
    const auto png = test::read_png(dir / "x.png", dir);  // pngtopam -alphapam: RGB_ALPHA
    ASSERT_TRUE(png);
    EXPECT_TRUE(test::same_pixels(want, *png, 0, 4, 0, "rgbe-pngtopam"));
}

}  // namespace
}  // namespace fbtrace::output
