// SGI image (`rgb`): byte-exact goldens at the run-length edges, netpbm's sgitopnm and
// OpenImageIO reading what we write (8- and 16-bit), and our reader on GIMP's and OpenImageIO's
// files against their reference images.
#include "output/formats/sgi.h"

#include <gtest/gtest.h>

#include "tests/output/oracle.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;
using Bytes = std::vector<std::uint8_t>;
namespace fs = std::filesystem;

/// The 512-byte header we write.
Bytes header(int bpc, int w, int h, int z) {
    Bytes b = {0x01, 0xda, 1, static_cast<std::uint8_t>(bpc), 0, 3};
    for (int v : {w, h, z}) {
        b.push_back(static_cast<std::uint8_t>(v >> 8));
        b.push_back(static_cast<std::uint8_t>(v));
    }
    b.insert(b.end(), {0, 0, 0, 0, 0, 0, bpc == 2 ? std::uint8_t{0xff} : std::uint8_t{0}, 0xff});
    b.resize(512, 0);
    return b;
}

/// A whole run-length file from its rows (index row + channel·ysize), tables computed.
Bytes file(Bytes head, const std::vector<Bytes>& rows) {
    std::size_t at = head.size() + rows.size() * 8;
    Bytes starts, lengths, data;
    for (const Bytes& r : rows) {
        for (int s = 24; s >= 0; s -= 8) {
            starts.push_back(static_cast<std::uint8_t>(at >> s));
            lengths.push_back(static_cast<std::uint8_t>(r.size() >> s));
        }
        at += r.size();
        data.insert(data.end(), r.begin(), r.end());
    }
    head.insert(head.end(), starts.begin(), starts.end());
    head.insert(head.end(), lengths.begin(), lengths.end());
    head.insert(head.end(), data.begin(), data.end());
    return head;
}

/// One edge_row() of channel c: every count boundary of 127-value packets, then the zero count.
Bytes edge_row_rle(int c) {
    const auto v = [c](int base) { return static_cast<std::uint8_t>(base + 7 * c); };
    const auto alt = [c](int i) { return static_cast<std::uint8_t>((i % 2 ? 200 : 201) + c); };
    return {0x81, v(10),                                   // 1 value: a literal of one
            0x02, v(30),                                   // 2: a run
            0x7f, v(50),                                   // 127: one full run
            0x7f, v(70),  0x81,   v(70),                   // 128: a run and a literal of one
            0x7f, v(90),  0x02,   v(90),                   // 129: a full run and a run of two
            0x7f, v(110), 0x7f,   v(110), 0x2e,   v(110),  // 300: 127 + 127 + 46
            0x86, alt(0), alt(1), alt(2), alt(3), alt(4), alt(5),  // alternating: one literal
            0x00};
}

TEST(Sgi, GoldenRunLengthEdges8Bit) {
    // One row of rgb; each channel offset by 7 so that the planes differ.
    const fb::TypedImage im = test::edge_image(T::kRgb);
    const int w = im.width;
    const Bytes expected =
        file(header(1, w, 1, 3), {edge_row_rle(0), edge_row_rle(1), edge_row_rle(2)});
    test::expect_golden("rgb", im, expected);
}

TEST(Sgi, GoldenOnePixelRgba) {
    const fb::TypedImage im = test::image_of(T::kRgba, 1, 1, {1, 2, 3, 4});
    const Bytes expected =
        file(header(1, 1, 1, 4), {{0x81, 1, 0}, {0x81, 2, 0}, {0x81, 3, 0}, {0x81, 4, 0}});
    test::expect_golden("rgb", im, expected);
}

TEST(Sgi, GoldenSixteenBitUnitsAndAlphaRamp) {
    // 2 x 2 rgba_16, bottom row first. The low bytes matter: 0x1234 and 0x1235 differ, so red's
    // bottom row is a literal of two 16-bit values; its top row a run of two.
    const fb::TypedImage im = test::image_of(
        T::kRgba16, 2, 2,
        {0x1234, 0xffff, 0, 0x0000, 0x1235, 0xffff, 0, 0x5555,    // row 0: alpha ramps 0 → 0x5555
         0xabcd, 0x00ff, 0, 0xaaaa, 0xabcd, 0x00ff, 0, 0xffff});  // row 1: 0xaaaa → 0xffff
    const Bytes expected =
        file(header(2, 2, 2, 4), {
                                     {0x00, 0x82, 0x12, 0x34, 0x12, 0x35, 0x00, 0x00},  // R row 0
                                     {0x00, 0x02, 0xab, 0xcd, 0x00, 0x00},              // R row 1
                                     {0x00, 0x02, 0xff, 0xff, 0x00, 0x00},              // G
                                     {0x00, 0x02, 0x00, 0xff, 0x00, 0x00},
                                     {0x00, 0x02, 0x00, 0x00, 0x00, 0x00},  // B
                                     {0x00, 0x02, 0x00, 0x00, 0x00, 0x00},
                                     {0x00, 0x82, 0x00, 0x00, 0x55, 0x55, 0x00, 0x00},  // A
                                     {0x00, 0x82, 0xaa, 0xaa, 0xff, 0xff, 0x00, 0x00},
                                 });
    test::expect_golden("rgb", im, expected);
}

TEST(Sgi, GoldenRgb16OneRowAlphaFreeRun) {
    const fb::TypedImage im = test::image_of(T::kRgb16, 3, 1, {7, 8, 9, 7, 8, 9, 7, 8, 0x0109});
    const Bytes expected =
        file(header(2, 3, 1, 3),
             {{0, 3, 0, 7, 0, 0}, {0, 3, 0, 8, 0, 0}, {0, 2, 0, 9, 0, 0x81, 0x01, 0x09, 0, 0}});
    test::expect_golden("rgb", im, expected);
}

// A 300 x 40 image with runs, ramps and noise, written by us, read by netpbm's strict sgitopnm
// and by OpenImageIO: the same values, 8 and 16 bits.
TEST(Sgi, NetpbmAndOpenImageIoReadWhatWeWrite) {
    FB_REQUIRE_TOOL("sgitopnm");
    FB_REQUIRE_TOOL("oiiotool");
    for (T t : {T::kRgb, T::kRgba, T::kRgb16, T::kRgba16}) {
        const std::string name = std::string("sgi-") + std::string(fb::data_type(t).name);
        SCOPED_TRACE(name);
        test::TempDir dir;
        const fb::TypedImage im = test::busy_image(t, 300, 40, 7);
        test::write_bytes(dir / "a.rgb", test::encode("rgb", im));
        const bool alpha = im.components() == 4;
        const bool wide = im.component() == fb::ComponentType::kU16;
        ASSERT_EQ(
            test::run_decoder("sgitopnm " + test::q(dir / "a.rgb") + " > " + test::q(dir / "n.ppm"))
                .exit_code,
            0);
        auto rgb = test::read_pnm(dir / "n.ppm");
        ASSERT_TRUE(rgb);
        EXPECT_EQ(rgb->maxval, wide ? 65535 : 255);
        EXPECT_TRUE(test::same_pixels(im, *rgb, 0, 3, 0, name + "-sgitopnm"));
        if (alpha) {
            ASSERT_EQ(test::run_decoder("sgitopnm -channel 3 " + test::q(dir / "a.rgb") + " > " +
                                        test::q(dir / "n.pgm"))
                          .exit_code,
                      0);
            auto a = test::read_pnm(dir / "n.pgm");
            ASSERT_TRUE(a);
            EXPECT_TRUE(test::same_pixels(im, *a, 3, 1, 0, name + "-sgitopnm-alpha"));
        }
        auto orgb = test::oiio_decode(dir / "a.rgb", "R,G,B", wide, dir);
        ASSERT_TRUE(orgb);
        EXPECT_TRUE(test::same_pixels(im, *orgb, 0, 3, 0, name + "-oiio"));
        if (alpha) {
            auto oa = test::oiio_decode(dir / "a.rgb", "A", wide, dir);
            ASSERT_TRUE(oa);
            EXPECT_TRUE(test::same_pixels(im, *oa, 3, 1, 0, name + "-oiio-alpha"));
        }
    }
}

// GIMP's files (uncompressed, RLE, "aggressive" RLE with shared rows, grey) against KDE's
// reference PNGs.
TEST(Sgi, ReadsGimpFilesLikeTheirReferencePngs) {
    FB_REQUIRE_SAMPLES();
    FB_REQUIRE_TOOL("pngtopam");
    const fs::path dir = test::samples_dir() / "kimageformats/autotests/read/rgb";
    int files = 0;
    for (const char* stem : {"rgb-gimp-2.8.10-uncompressed", "rgb-gimp-2.8.10-rle",
                             "rgb-gimp-2.8.10-aggressive-rle", "rgb", "bw", "testcard_rgba"}) {
        SCOPED_TRACE(stem);
        test::TempDir tmp;
        const fs::path rgb = dir / (std::string(stem) + ".rgb");
        const auto im = test::decode("rgb", test::read_bytes(rgb), rgb.string());
        ASSERT_TRUE(im);
        const auto ref = test::read_png(dir / (std::string(stem) + ".png"), tmp);
        ASSERT_TRUE(ref);
        EXPECT_TRUE(
            test::same_pixels(*im, *ref, 0, im->components(), 0, std::string("gimp-") + stem));
        ++files;
    }
    EXPECT_EQ(files, 6);
}

// OpenImageIO's own 8- and 16-bit files, verbatim and RLE, against sgitopnm and OpenImageIO.
TEST(Sgi, ReadsOpenImageIoFilesLikeNetpbmAndOpenImageIo) {
    FB_REQUIRE_SAMPLES();
    FB_REQUIRE_TOOL("sgitopnm");
    FB_REQUIRE_TOOL("oiiotool");
    const fs::path dir = test::samples_dir() / "oiio-testsuite/testsuite/sgi/ref";
    for (const char* stem : {"norle-8", "rle-8", "norle-16", "rle-16"}) {
        SCOPED_TRACE(stem);
        test::TempDir tmp;
        const fs::path sgi = dir / (std::string(stem) + ".sgi");
        const auto im = test::decode("rgb", test::read_bytes(sgi), sgi.string());
        ASSERT_TRUE(im);
        const bool wide = im->component() == fb::ComponentType::kU16;
        EXPECT_EQ(wide, std::string(stem).ends_with("16"));
        ASSERT_EQ(test::run_decoder("sgitopnm " + test::q(sgi) + " > " + test::q(tmp / "n.ppm"))
                      .exit_code,
                  0);
        auto n = test::read_pnm(tmp / "n.ppm");
        ASSERT_TRUE(n);
        EXPECT_TRUE(test::same_pixels(*im, *n, 0, 3, 0, std::string("oiio-sgi-") + stem));
        auto o = test::oiio_decode(sgi, "R,G,B", wide, tmp);
        ASSERT_TRUE(o);
        EXPECT_TRUE(test::same_pixels(*im, *o, 0, 3, 0, std::string("oiio-sgi-oiio-") + stem));
    }
}

TEST(Sgi, RefusesOtherTypesAndSizes) {
    ByteSink a, b;
    EXPECT_FALSE(find_format("rgb")->write(test::sample_image(T::kZ, 1, 1), {}, a));
    EXPECT_EQ(a.error(),
              "format \"rgb\" cannot hold type \"z\" (accepted: rgba, rgb, rgba_16, rgb_16, "
              "rgbe)");
    fb::TypedImage wide;
    wide.allocate(T::kRgb, 65536, 1);
    EXPECT_FALSE(find_format("rgb")->write(wide, {}, b));
    EXPECT_EQ(b.error(),
              "cannot write a 65536 x 1 image as \"rgb\": SGI images hold 1 to 65535 pixels in "
              "each direction");
}

}  // namespace
}  // namespace fbtrace::output
