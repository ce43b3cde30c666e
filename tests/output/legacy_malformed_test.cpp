// Malformed files for every hand-written legacy reader (rla/rlb, pic, Zpic, alias, rgb, iff
// with and without depth, qntpal/qntntsc): truncated at every length, bytes corrupted one at a time
// and at random, lying run counts, offsets past the end, huge dimensions. Each read must fail with
// "path: offset N: …" or succeed with a consistent image, never crash or read out of bounds:
// this file also builds into fbtrace_formats_asan_tests, under AddressSanitizer and UBSan.
// The subjects beyond the hand-picked ones come from a walk of the registry.
#include <gtest/gtest.h>

#include <functional>

#include "output/formats/alias_pix.h"
#include "output/formats/format.h"
#include "output/formats/maya_iff.h"
#include "output/formats/quantel.h"
#include "output/formats/rla.h"
#include "output/formats/sgi.h"
#include "output/formats/softimage_pic.h"
#include "tests/support/test_support.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;
using Bytes = std::vector<std::uint8_t>;

Bytes written(const FormatDesc& format, const fb::TypedImage& image) {
    ByteSink sink;
    EXPECT_TRUE(format.write(image, {}, sink)) << sink.error();
    return sink.bytes();
}

/// A Maya IFF file of `colour` and its depth (ZBUF chunks), as "+rgba,z" writes it.
Bytes written_with_depth(const fb::TypedImage& colour, const fb::TypedImage& depth) {
    const Layer layers[2] = {
        {fb::BufferId::kRgba, fb::Interp::kInterpolate, fb::UserContent::kMaterial, &colour},
        {fb::BufferId::kZ, fb::Interp::kLast, fb::UserContent::kMaterial, &depth}};
    ByteSink sink;
    EXPECT_TRUE(maya_iff_format().write_layers(std::span<const Layer>(layers), {}, sink))
        << sink.error();
    return sink.bytes();
}

/// An image of `t` whose every component is `v`.
fb::TypedImage filled(T t, int w, int h, std::uint32_t v) {
    fb::TypedImage im;
    im.allocate(t, w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < im.components(); ++c)
                im.set_uint(x, y, c, v);
    return im;
}

/// A one-row image whose pixel x has components 1 + x + w·c (channels planar: R 1 2 3 …).
fb::TypedImage counting(T t, int w) {
    fb::TypedImage im;
    im.allocate(t, w, 1);
    for (int x = 0; x < w; ++x)
        for (int c = 0; c < im.components(); ++c)
            im.set_uint(x, 0, c, static_cast<std::uint32_t>(1 + x + w * c));
    return im;
}

/// One reader and a valid file of its format, written by our writer. `mutate`: false where
/// every byte value is valid (a Quantel frame), so corrupting bytes tests nothing.
struct Subject {
    std::string name;
    ReadFn read;
    Bytes valid;
    std::string path;
    bool mutate = true;
};

/// Images with runs, literals and noise, so that every packet kind is in the valid files.
fb::TypedImage busy(T t, int w, int h) {
    fb::TypedImage im = test::sample_image(t, w, h, 21);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < im.components(); ++c)
                if (y % 2 == 0 && x < w / 2) im.set_uint(x, y, c, 77);
    return im;
}

class LegacyMalformed : public ::testing::Test {
  protected:
    void SetUp() override {
        const std::string dir = dir_.path().string() + "/";
        subjects_ = {
            {"rla", read_rla, written(rla_format(), busy(T::kRgba, 70, 6)), dir + "a.rla"},
            {"rla 16-bit", read_rla, written(rla_format(), busy(T::kRgba16, 40, 5)), dir + "b.rla"},
            {"rlb", read_rla, written(rlb_format(), busy(T::kRgba, 50, 4)), dir + "c.rlb"},
            {"pic", read_pic, written(pic_format(), busy(T::kRgba, 300, 4)), dir + "d.pic"},
            {"alias", read_alias_pix, written(alias_pix_format(), busy(T::kRgb, 300, 4)),
             dir + "e.pix"},
            {"rgb", read_sgi, written(sgi_format(), busy(T::kRgba, 70, 6)), dir + "f.rgb"},
            {"rgb 16-bit", read_sgi, written(sgi_format(), busy(T::kRgb16, 40, 5)), dir + "g.rgb"},
            {"iff", read_maya_iff, written(maya_iff_format(), busy(T::kRgba, 70, 66)),
             dir + "h.iff"},
            {"iff 16-bit", read_maya_iff, written(maya_iff_format(), busy(T::kRgb16, 20, 3)),
             dir + "i.iff"},
            {"iff depth", read_maya_iff,
             written_with_depth(busy(T::kRgba, 70, 66), test::sample_image(T::kZ, 70, 66, 5)),
             dir + "j.iff"},
            {"Zpic", read_zpic, written(zpic_format(), test::sample_image(T::kZ, 7, 3)),
             dir + "z.Zpic"},
            {"qntpal", read_quantel, written(qntpal_format(), busy(T::kRgb, 720, 576)),
             dir + "q.yuv", false},
        };
        // The Zpic's size comes from the picture beside it.
        const Bytes pic = written(pic_format(), test::sample_image(T::kRgba, 7, 3));
        test::write_text(dir + "z.pic", std::string(pic.begin(), pic.end()));
        add_every_other_reader(dir);
    }

    /// Every other registry row whose reader is ours (not OpenImageIO's): a file of its default
    /// type, at its fixed frame size if it has one (then every byte value is valid: no
    /// mutation), with the file its reader needs beside it.
    void add_every_other_reader(const std::string& dir) {
        for (const FormatDesc& f : formats()) {
            if (!f.read || f.library_reads || subject_named(f.keyword)) continue;
            const auto [w, h] = f.frame_size.first ? f.frame_size : std::pair{70, 6};
            const std::string stem = dir + "walk_" + std::string(f.keyword) + ".";
            const std::string path =
                stem + std::string(f.extensions.empty() ? f.keyword : f.extensions.front());
            if (!f.sidecar.empty()) {
                const FormatDesc& beside = *find_format(f.sidecar);
                const Bytes b = written(beside, test::sample_image(default_type(beside), w, h));
                test::write_text(stem + std::string(beside.extensions.front()),
                                 std::string(b.begin(), b.end()));
            }
            subjects_.push_back({std::string(f.keyword), f.read,
                                 written(f, test::sample_image(default_type(f), w, h, 21)), path,
                                 f.frame_size.first == 0});
        }
    }

    bool subject_named(std::string_view name) const {
        for (const Subject& s : subjects_)
            if (s.name == name) return true;
        return false;
    }

    /// Reads `bytes` as `s`: failure must name the path and an offset; success a sane image.
    static void expect_safe(const Subject& s, const Bytes& bytes, const std::string& what) {
        std::string error;
        const std::optional<fb::TypedImage> im = s.read(bytes, s.path, error);
        if (!im) {
            EXPECT_EQ(error.rfind(s.path + ": offset ", 0), 0u)
                << s.name << " " << what << ": " << error;
            return;
        }
        EXPECT_GT(im->width, 0) << s.name << " " << what;
        EXPECT_GT(im->height, 0) << s.name << " " << what;
        EXPECT_EQ(im->bytes.size(),
                  im->values() * static_cast<std::size_t>(fb::component_bytes(im->component())))
            << s.name << " " << what;
    }

    test::TempDir dir_;
    std::vector<Subject> subjects_;
};

// The walk above reaches every reader of ours: a new format is covered the day it lands.
TEST_F(LegacyMalformed, EveryReaderOfOursIsASubject) {
    for (const FormatDesc& f : formats())
        if (f.read && !f.library_reads) {
            EXPECT_TRUE(subject_named(f.keyword)) << f.keyword;
        }
}

TEST_F(LegacyMalformed, ValidFilesRead) {
    for (const Subject& s : subjects_) {
        std::string error;
        EXPECT_TRUE(s.read(s.valid, s.path, error)) << s.name << ": " << error;
    }
}

// Every prefix of the small files (and a spread of the Quantel frame's) is refused.
TEST_F(LegacyMalformed, TruncatedFilesAreRefusedAtEveryLength) {
    for (const Subject& s : subjects_) {
        const std::size_t n = s.valid.size();
        const std::size_t step = n > 20000 ? n / 400 : 1;
        for (std::size_t len = 0; len < n; len += len < 2048 ? 1 : step) {
            const Bytes cut(s.valid.begin(), s.valid.begin() + static_cast<std::ptrdiff_t>(len));
            std::string error;
            const bool read = s.read(cut, s.path, error).has_value();
            EXPECT_FALSE(read) << s.name << " truncated to " << len << " of " << n << " bytes";
            if (read) break;
            EXPECT_EQ(error.rfind(s.path + ": offset ", 0), 0u) << s.name << ": " << error;
        }
    }
}

// Each of the first bytes set to 0, 0xFF, 0x7F, 0x80 and flipped in its low bit; then random
// corruptions of one to four bytes anywhere.
TEST_F(LegacyMalformed, CorruptedBytesNeverCrash) {
    for (const Subject& s : subjects_) {
        if (!s.mutate) continue;
        const std::size_t n = std::min<std::size_t>(s.valid.size(), 1500);
        for (std::size_t at = 0; at < n; ++at)
            for (int v : {0x00, 0xff, 0x7f, 0x80, s.valid[at] ^ 1}) {
                Bytes b = s.valid;
                b[at] = static_cast<std::uint8_t>(v);
                expect_safe(s, b, "byte " + std::to_string(at) + " = " + std::to_string(v));
            }
        std::uint32_t state = 12345;
        const auto next = [&state] {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            return state;
        };
        for (int round = 0; round < 300; ++round) {
            Bytes b = s.valid;
            for (std::uint32_t k = 0; k <= next() % 4; ++k)
                b[next() % b.size()] = static_cast<std::uint8_t>(next());
            expect_safe(s, b, "random round " + std::to_string(round));
        }
    }
}

std::string error_of(ReadFn read, const Bytes& bytes) {
    std::string error;
    EXPECT_FALSE(read(bytes, "bad", error));
    return error;
}

void put32(Bytes& b, std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
        b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

TEST(LegacyMalformedSgi, LyingCountsOffsetsAndHugeSizes) {
    // 3 x 1 rgb: tables at 512 (starts) and 524 (lengths), red's row at 536: 0x83 1 2 3 0.
    const Bytes valid = written(sgi_format(), counting(T::kRgb, 3));
    Bytes b = valid;
    b[536] = 0x85;
    EXPECT_EQ(error_of(read_sgi, b),
              "bad: offset 536: row 0 of channel 0: a packet of 5 values at x = 0 passes the "
              "row's width of 3");
    b = valid;
    put32(b, 512, 0x00ffffff);
    EXPECT_EQ(error_of(read_sgi, b),
              "bad: offset 512: row 0 of channel 0: its data, bytes 16777215 to 16777220, lies "
              "past the end of the file (551 bytes)");
    b = valid;
    b[540] = 0x7f;  // red's zero count becomes a run of 127 past the row's end
    EXPECT_NE(error_of(read_sgi, b).find("passes the row's width of 3"), std::string::npos);
    b = valid;
    for (std::size_t at : {std::size_t{6}, std::size_t{8}})
        b[at] = b[at + 1] = 0xff;
    EXPECT_EQ(error_of(read_sgi, b),
              "bad: offset 6: image of 65535 x 65535 pixels of type \"rgb\" is larger than the "
              "readers' limit of 1024 MiB");
}

TEST(LegacyMalformedRla, LyingCountsOffsetsAndHugeSizes) {
    // 2 x 1 rgba: the offset table at 740, the scanline at 744: red's record 0 3, 0xfe 1 2.
    const Bytes valid = written(rla_format(), counting(T::kRgba, 2));
    Bytes b = valid;
    b[746] = 0x7f;
    EXPECT_EQ(error_of(read_rla, b),
              "bad: offset 746: scanline 0 channel 0: a packet of 128 bytes at x = 0 passes the "
              "scanline's width of 2");
    b = valid;
    put32(b, 740, 0x10000);
    EXPECT_EQ(error_of(read_rla, b),
              "bad: offset 740: scanline 0 starts at offset 65536, past the end of the file (764 "
              "bytes)");
    b = valid;
    b[745] = 0xff;  // red's record claims 255 bytes
    EXPECT_EQ(error_of(read_rla, b),
              "bad: offset 746: file truncated: scanline 0 channel 0 needs bytes 746 to 1001, the "
              "file has 764");
    b = valid;
    for (std::size_t at : {std::size_t{10}, std::size_t{14}}) {
        b[at] = 0x7f;
        b[at + 1] = 0xfe;
    }
    EXPECT_EQ(error_of(read_rla, b),
              "bad: offset 8: image of 32767 x 32767 pixels of type \"rgba\" is larger than the "
              "readers' limit of 1024 MiB");
    b = valid;
    b[10] = 0xff;  // active right −255: left of the left edge
    EXPECT_NE(error_of(read_rla, b).find("both must be at least 1"), std::string::npos);
}

TEST(LegacyMalformedPic, LyingCountsPacketsAndHugeSizes) {
    // 4 x 1 of one colour: packets at 104, then the RGB run 0x83 r g b and the A run 0x83 a.
    const Bytes valid = written(pic_format(), filled(T::kRgba, 4, 1, 9));
    Bytes b = valid;
    b[112] = 0xff;  // a run of 128
    EXPECT_EQ(error_of(read_pic, b),
              "bad: offset 112: scanline 0: a packet of 128 pixels at x = 0 does not fit its "
              "width of 4");
    b = valid;
    b[108] = 1;  // the A packet says another follows: the pixels are read as a packet
    EXPECT_EQ(error_of(read_pic, b), "bad: offset 113: unsupported 9-bit channels (8 or 16)");
    Bytes chain(104 + 40, 0);
    std::copy(valid.begin(), valid.begin() + 104, chain.begin());
    for (std::size_t at = 104; at < chain.size(); at += 4)
        chain[at] = 1, chain[at + 1] = 8, chain[at + 2] = 2, chain[at + 3] = 0x80;
    EXPECT_EQ(error_of(read_pic, chain), "bad: offset 136: more than 8 channel packets");
    b = valid;
    b[92] = b[93] = b[94] = b[95] = 0xff;
    EXPECT_EQ(error_of(read_pic, b),
              "bad: offset 92: image of 65535 x 65535 pixels of type \"rgba\" is larger than the "
              "readers' limit of 1024 MiB");
    b = valid;
    b[94] = 0x40;  // 4 x 16384: far more scanlines than bytes
    EXPECT_EQ(error_of(read_pic, b),
              "bad: offset 112: file truncated: 4 x 16385 pixels at the least needs bytes 112 to "
              "98422, the file has 118");
}

TEST(LegacyMalformedAlias, LyingCountsAndHugeSizes) {
    const Bytes valid = written(alias_pix_format(), filled(T::kRgb, 4, 2, 5));
    Bytes b = valid;
    b[10] = 9;
    EXPECT_EQ(error_of(read_alias_pix, b),
              "bad: offset 10: scanline 0: a run of 9 pixels at x = 0 does not fit its width of 4");
    b[10] = 0;
    EXPECT_NE(error_of(read_alias_pix, b).find("a run of 0 pixels"), std::string::npos);
    b = valid;
    b[0] = b[1] = b[2] = b[3] = 0xff;
    EXPECT_EQ(error_of(read_alias_pix, b),
              "bad: offset 0: image of 65535 x 65535 pixels of type \"rgb\" is larger than the "
              "readers' limit of 1024 MiB");
    b = valid;
    b[2] = 0x10;  // 4 x 4098 scanlines in 18 bytes
    EXPECT_EQ(error_of(read_alias_pix, b),
              "bad: offset 10: file truncated: 4 x 4098 pixels at the least needs bytes 10 to "
              "16402, the file has 18");
}

TEST(LegacyMalformedIff, TilesChunksCountsAndHugeSizes) {
    // 2 x 2 rgb of one colour: FOR4 at 0, TBHD at 12 (data 20), FOR4 TBMP at 44, RGBA at 56
    // (size at 60, coordinates at 64, planes from 72: 0x83 b 0x83 g 0x83 r).
    const Bytes valid = written(maya_iff_format(), filled(T::kRgb, 2, 2, 3));
    Bytes b = valid;
    b[69] = 5;
    b[71] = 5;
    EXPECT_EQ(error_of(read_maya_iff, b),
              "bad: offset 64: tile 0 (0, 0) to (5, 5) lies outside the 2 x 2 image");
    b = valid;
    b[72] = 0x87;
    EXPECT_EQ(error_of(read_maya_iff, b),
              "bad: offset 72: tile 0 plane 0: a packet of 8 bytes at pixel 0 passes the tile's 4");
    b = valid;
    put32(b, 60, 4000);
    EXPECT_EQ(error_of(read_maya_iff, b),
              "bad: offset 60: chunk of 4000 bytes passes the end of its form at 80");
    b = valid;
    b[39] = 2;  // two tiles announced
    EXPECT_EQ(error_of(read_maya_iff, b),
              "bad: offset 80: the header announces 2 tiles, the file holds 1");
    b = valid;
    put32(b, 20, 100000);
    put32(b, 24, 100000);
    EXPECT_EQ(error_of(read_maya_iff, b),
              "bad: offset 20: image of 100000 x 100000 pixels of type \"rgb\" is larger than the "
              "readers' limit of 1024 MiB");
    // A tiny chunk claiming a huge tile, and tiles that leave pixels uncovered: refused before
    // the image is allocated.
    b = valid;
    put32(b, 20, 2000);
    put32(b, 24, 2000);
    for (std::size_t at : {std::size_t{68}, std::size_t{70}})
        b[at] = 0x07, b[at + 1] = 0xcf;  // x2, y2 = 1999
    EXPECT_EQ(error_of(read_maya_iff, b),
              "bad: offset 64: tile 0 claims 12000000 values, its 6 bytes of run-length data code "
              "at most 384");
    b = valid;
    put32(b, 24, 3);
    EXPECT_EQ(error_of(read_maya_iff, b),
              "bad: offset 80: the tiles cover at most 4 of the image's 6 pixels");
    b = valid;
    put32(b, 4, 0xfffffff0);
    EXPECT_EQ(error_of(read_maya_iff, b),
              "bad: offset 8: file truncated: the CIMG form needs bytes 8 to 4294967288, the file "
              "has 80");
}

}  // namespace
}  // namespace fbtrace::output
