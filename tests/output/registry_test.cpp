// Tests of the format registry: its table, look-ups, detection, and a walk that round-trips
// every (format, type) pair it lists through the writer and the reader.
#include "output/formats/format.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

#include "tests/support/test_support.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;

/// The type a reader returns for a written type where the file cannot tell them apart.
fb::DataTypeId read_back_type(const FormatDesc& f, fb::DataTypeId written) {
    // st stores coverage and a_fp alike (magic 15).
    if (written == T::kCoverage && f.keyword == "st") return T::kAFp;
    // RGBE bytes in an 8-bit RGBA format come back as the RGBA bytes they are (exr's metadata
    // and map's directory name the type).
    if (written == T::kRgbe && f.keyword != "ht" && f.keyword != "hdr" && f.keyword != "map" &&
        f.keyword != "exr")
        return T::kRgba;
    return written;
}

/// Lossy formats: the largest difference per 8-bit component a smooth image may show (jpg),
/// or the mean difference (Quantel's 4:2:2 Y'CbCr, which a gradient survives within 2 levels),
/// as the rows state them.
int tolerance(const FormatDesc& f) {
    return f.lossy.max_difference;
}
double mean_tolerance(const FormatDesc& f) {
    return f.lossy.mean_difference;
}

/// A smooth image for 4:2:2 chroma: gradients it keeps to within a level.
fb::TypedImage gradient(fb::DataTypeId type, int w, int h) {
    fb::TypedImage im;
    im.allocate(type, w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < im.components(); ++c)
                im.set_uint(x, y, c,
                            static_cast<std::uint32_t>((x / 4 + y / 3 + 60 * c) % 200 + 20));
    return im;
}

/// A smooth image (gradients) for lossy formats, where noise would measure the codec.
fb::TypedImage smooth_image(T type, int w, int h) {
    fb::TypedImage im;
    im.allocate(type, w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < im.components(); ++c)
                im.set_uint(x, y, c,
                            static_cast<std::uint32_t>(40 + x * 120 / std::max(1, w - 1) + y * 10 +
                                                       c * 20));
    return im;
}

int max_difference(const fb::TypedImage& a, const fb::TypedImage& b) {
    int m = 0;
    for (std::size_t i = 0; i < a.bytes.size() && i < b.bytes.size(); ++i)
        m = std::max(m, std::abs(int(a.bytes[i]) - int(b.bytes[i])));
    return m;
}

std::vector<std::uint8_t> write_to_memory(const FormatDesc& f, const fb::TypedImage& im) {
    ByteSink sink;
    EXPECT_TRUE(f.write(im, {}, sink)) << f.keyword << ": " << sink.error();
    return sink.bytes();
}

TEST(Registry, ListsTheImplementedFormatsInSeedOrder) {
    std::vector<std::string_view> keywords;
    for (const FormatDesc& f : formats())
        keywords.push_back(f.keyword);
    EXPECT_EQ(keywords, (std::vector<std::string_view>{
                            "rla",     "rlb", "pic",     "Zpic", "alias", "rgb", "jpg", "tif",
                            "tifu",    "iff", "picture", "hdr",  "ppm",   "tga", "bmp", "qntpal",
                            "qntntsc", "ct",  "st",      "vt",   "wt",    "zt",  "nt",  "mt",
                            "tt",      "bit", "ht",      "map",  "null",  "exr", "png"}));
}

TEST(Registry, EveryRowIsWellFormed) {
    std::set<std::string_view> extensions;
    for (const FormatDesc& f : formats()) {
        SCOPED_TRACE(std::string(f.keyword));
        EXPECT_FALSE(f.types.empty());
        EXPECT_EQ(std::set<T>(f.types.begin(), f.types.end()).size(), f.types.size());
        EXPECT_NE(f.encode, nullptr);
        EXPECT_FALSE(f.compression.empty());
        EXPECT_FALSE(f.description.empty());
        EXPECT_GT(f.max_dimension, 0);
        EXPECT_EQ(f.multi_type, f.encode_layers != nullptr);
        EXPECT_EQ(f.multi_type, f.channel_names != nullptr);
        // Every format but null and picture (no published layout) has a reader; all but tga
        // (no signature) a sniffer.
        EXPECT_EQ(f.read == nullptr, f.keyword == "null" || f.keyword == "picture");
        EXPECT_EQ(f.sniff == nullptr,
                  f.keyword == "null" || f.keyword == "tga" || f.keyword == "picture");
        for (std::string_view e : f.extensions)
            EXPECT_TRUE(extensions.insert(e).second) << e;
        EXPECT_EQ(find_format(f.keyword), &f);
    }
}

TEST(Registry, LooksUpKeywordsAndTypes) {
    const FormatDesc* ct = find_format("ct");
    ASSERT_NE(ct, nullptr);
    EXPECT_EQ(default_type(*ct), T::kRgba);
    EXPECT_TRUE(accepts(*ct, T::kRgba16));
    EXPECT_FALSE(accepts(*ct, T::kRgb));
    EXPECT_EQ(accepted_list(*ct), "rgba, rgba_16, rgba_fp, rgbe");
    EXPECT_EQ(accepted_list(*find_format("st")), "a, a_16, a_fp, coverage");
    // The seed's synonyms: s where a is, never listed apart.
    EXPECT_TRUE(accepts(*find_format("st"), T::kS16));
    EXPECT_FALSE(accepts(*ct, T::kS));
    // iff holds its depth only beside the colour; exr and iff hold several types a file.
    const FormatDesc* iff = find_format("iff");
    EXPECT_FALSE(accepts(*iff, T::kZ));
    EXPECT_TRUE(holds_beside(*iff, T::kZ));
    EXPECT_FALSE(holds_beside(*ct, T::kZ));
    EXPECT_EQ(accepted_list(*iff), "rgb, rgba, rgb_16, rgba_16, rgbe; z beside one of them");
    EXPECT_EQ(multi_type_formats(), "iff, exr");
    EXPECT_EQ(default_type(*find_format("zt")), T::kZ);
    EXPECT_EQ(default_type(*find_format("ht")), T::kRgbe);
    EXPECT_EQ(find_format("CT"), nullptr);  // keywords are case-sensitive, as in mental ray
    EXPECT_EQ(find_format("xyz"), nullptr);
    const FormatDesc* null = find_format("null");
    ASSERT_NE(null, nullptr);
    for (const fb::DataTypeDesc& d : fb::data_types())  // mental ray's, not Cryptomatte or deep
        EXPECT_EQ(accepts(*null, d.id), d.components > 0) << d.name;
    EXPECT_EQ(default_type(*null), T::kRgba);
    EXPECT_EQ(null->read, nullptr);
}

TEST(Registry, FormatTable) {
    const std::string table = format_table();
    EXPECT_EQ(table.substr(0, table.find('\n')).find("format"), 0u);
    for (const FormatDesc& f : formats()) {
        std::string row = "\n";
        row += f.keyword;
        row += ' ';
        EXPECT_NE(table.find(row), std::string::npos) << f.keyword;
    }
    EXPECT_NE(table.find("rgba#, rgba_16, rgba_fp"), std::string::npos) << table;
    EXPECT_NE(table.find("a#, a_16, a_fp, coverage"), std::string::npos);
    EXPECT_NE(table.find("+z"), std::string::npos) << table;  // iff's depth, beside the colour
    EXPECT_NE(table.find("s, s_16, s_fp: accepted wherever a, a_16, a_fp are"), std::string::npos);
    EXPECT_NE(table.find("mental images depth map (8)"), std::string::npos);
    EXPECT_NE(table.find("any"), std::string::npos);
    EXPECT_NE(table.find("null, deleted on close, write only"), std::string::npos);
}

// Every pair of the registry: write, detect, read back, same typed image. Files go to disk: a
// Zpic is read with the size of the .pic of the same name beside it. Quantel frames have one
// size.
TEST(Registry, EveryFormatRoundTripsEveryTypeItAccepts) {
    const std::vector<std::pair<int, int>> sizes = {{1, 1}, {3, 5}, {257, 3}};
    int pairs = 0;
    for (const FormatDesc& f : formats()) {
        if (!f.read) continue;
        const std::pair<int, int> fixed = f.frame_size;
        for (T t : f.types) {
            for (auto [w, h] : fixed.first ? std::vector<std::pair<int, int>>{fixed} : sizes) {
                std::string trace(f.keyword);
                trace += ' ';
                trace += fb::data_type(t).name;
                trace += ' ' + std::to_string(w) + 'x' + std::to_string(h);
                SCOPED_TRACE(trace);
                const fb::TypedImage im = mean_tolerance(f) > 0 ? gradient(t, w, h)
                                          : tolerance(f) > 0    ? smooth_image(t, w, h)
                                                             : test::sample_image(t, w, h, w * h);
                const std::vector<std::uint8_t> bytes = write_to_memory(f, im);
                test::TempDir dir;
                std::string name = "image.";
                name += f.extensions.empty() ? f.keyword : f.extensions.front();
                const std::string path = (dir / name).string();
                test::write_text(path, std::string(bytes.begin(), bytes.end()));
                if (!f.sidecar.empty()) {  // Zpic: the pic beside it
                    const FormatDesc& beside = *find_format(f.sidecar);
                    const std::vector<std::uint8_t> pic =
                        write_to_memory(beside, test::sample_image(default_type(beside), w, h));
                    test::write_text(dir / ("image." + std::string(beside.extensions.front())),
                                     std::string(pic.begin(), pic.end()));
                }
                const FormatDesc* detected = detect_format(bytes, path);
                ASSERT_NE(detected, nullptr);
                EXPECT_EQ(detected->read, f.read);  // tif and tifu share a reader
                std::string error;
                const std::optional<fb::TypedImage> back = f.read(bytes, path, error);
                ASSERT_TRUE(back) << error;
                EXPECT_EQ(back->type, read_back_type(f, t));
                EXPECT_EQ(back->width, w);
                EXPECT_EQ(back->height, h);
                if (mean_tolerance(f) > 0) {
                    ASSERT_EQ(back->bytes.size(), im.bytes.size());
                    double sum = 0;
                    for (std::size_t i = 0; i < im.bytes.size(); ++i)
                        sum += std::abs(int{back->bytes[i]} - int{im.bytes[i]});
                    EXPECT_LE(sum / static_cast<double>(im.bytes.size()), mean_tolerance(f));
                } else if (tolerance(f) == 0) {
                    EXPECT_EQ(back->bytes, im.bytes);
                } else {
                    EXPECT_LE(max_difference(*back, im), tolerance(f));
                }
            }
            ++pairs;
        }
    }
    // rla 7, rlb 2, pic 5, Zpic, alias, rgb 5, jpg, tif 5, tifu 7, iff 5, hdr, ppm, tga 3, bmp,
    // qntpal, qntntsc, ct 4, st 4, vt, wt, zt, nt, mt, tt, bit, ht, map 20 (every type but the
    // synonyms s, s_16, s_fp), exr 21 (with the three Cryptomatte types and deep), png 5 (picture
    // has no reader).
    EXPECT_EQ(pairs, 7 + 2 + 5 + 1 + 1 + 5 + 1 + 5 + 7 + 5 + 1 + 1 + 3 + 1 + 1 + 1 + 4 + 4 + 8 +
                         20 + 21 + 5);
}

// An image of a synonym's type (s_16) written by any format that takes it gives the file of
// the type it stands for (a_16), byte for byte.
TEST(Registry, SynonymImagesWriteTheFilesOfTheirTypes) {
    int files = 0;
    for (const FormatDesc& f : formats())
        for (const auto& [s, a] :
             {std::pair{T::kS, T::kA}, {T::kS16, T::kA16}, {T::kSFp, T::kAFp}}) {
            if (!accepts(f, a)) continue;
            SCOPED_TRACE(std::string(f.keyword) + " " + std::string(fb::data_type(s).name));
            const fb::TypedImage alpha = test::sample_image(a, 5, 3, 4);
            fb::TypedImage synonym = alpha;
            synonym.type = s;
            EXPECT_EQ(write_to_memory(f, synonym), write_to_memory(f, alpha));
            ++files;
        }
    EXPECT_EQ(files, 12);  // st, map, null, exr
}

TEST(Registry, WritesThroughAFileSink) {
    test::TempDir dir;
    const FormatDesc* zt = find_format("zt");
    const fb::TypedImage im = test::sample_image(T::kZ, 4, 3);
    ByteSink sink;
    ASSERT_TRUE(sink.open_file(dir / "depth.zt")) << sink.error();
    ASSERT_TRUE(zt->write(im, {}, sink));
    ASSERT_TRUE(sink.commit()) << sink.error();
    const std::vector<std::uint8_t> bytes = test::read_bytes(dir / "depth.zt");
    std::string error;
    const std::optional<fb::TypedImage> back = zt->read(bytes, "depth.zt", error);
    ASSERT_TRUE(back) << error;
    EXPECT_EQ(back->bytes, im.bytes);
}

TEST(Registry, DetectsByContentThenExtension) {
    const fb::TypedImage a = test::sample_image(T::kA, 2, 2);
    const std::vector<std::uint8_t> st = write_to_memory(*find_format("st"), a);
    EXPECT_EQ(detect_format(st, "misnamed.ct"), find_format("st"));  // content wins
    EXPECT_EQ(detect_format(st, "noext"), find_format("st"));
    // Magic 5: vt, or wt when the name says so (wt readers accept 5).
    std::vector<std::uint8_t> five =
        write_to_memory(*find_format("vt"), test::sample_image(T::kVta, 1, 1));
    EXPECT_EQ(detect_format(five, "a.vt"), find_format("vt"));
    EXPECT_EQ(detect_format(five, "a.WT"), find_format("wt"));
    EXPECT_EQ(detect_format(five, "a.png"), find_format("vt"));
    // Unrecognised content: by extension, only formats with a reader.
    const std::vector<std::uint8_t> junk = {42, 1, 2, 3};
    EXPECT_EQ(detect_format(junk, "x.zt"), find_format("zt"));
    EXPECT_EQ(detect_format(junk, "x.null"), nullptr);
    EXPECT_EQ(detect_format(junk, "x.png"), find_format("png"));
    EXPECT_EQ(detect_format(junk, "x.unknown"), nullptr);
}

// One extension look-up for detection and the tools, case-insensitive.
TEST(Registry, FindsFormatsByExtensionInAnyCase) {
    EXPECT_EQ(find_format_by_extension("shots/a.RLA"), find_format("rla"));
    EXPECT_EQ(find_format_by_extension("b.Tiff"), find_format("tif"));
    EXPECT_EQ(find_format_by_extension("c.sgi"), find_format("rgb"));
    EXPECT_EQ(find_format_by_extension("d.unknown"), nullptr);
    EXPECT_EQ(find_format_by_extension("noext"), nullptr);
}

TEST(Registry, EveryFormatStatesItsLineOrder) {
    for (const FormatDesc& f : formats()) {
        SCOPED_TRACE(std::string(f.keyword));
        EXPECT_NE(f.line_order, LineOrder::kUnstated);
        // Only formats without stored rows say none: null and picture (no published layout).
        EXPECT_EQ(f.line_order == LineOrder::kNone, f.keyword == "null" || f.keyword == "picture");
        // SPEC.md §5: mental images files go bottom to top.
        if (f.description.starts_with("mental images")) {
            EXPECT_EQ(f.line_order, LineOrder::kBottomUp);
        }
    }
    EXPECT_EQ(find_format("png")->line_order, LineOrder::kTopDown);
    EXPECT_EQ(find_format("pic")->line_order, LineOrder::kTopDown);  // Softimage: top row first
    EXPECT_EQ(find_format("rla")->line_order, LineOrder::kBottomUp);
    EXPECT_EQ(line_order_name(LineOrder::kBottomUp), "bottom-to-top");
    EXPECT_EQ(line_order_name(LineOrder::kTopDown), "top-to-bottom");
    EXPECT_EQ(line_order_name(LineOrder::kNone), "none");
}

TEST(Registry, FilesWeWriteStateTheRowsLineOrder) {
    for (const FormatDesc& f : formats()) {
        if (!f.layout) continue;
        SCOPED_TRACE(std::string(f.keyword));
        const std::vector<std::uint8_t> bytes =
            write_to_memory(f, test::sample_image(default_type(f), 3, 2));
        const FileLayout layout = file_layout(f, bytes);
        EXPECT_EQ(layout.line_order, f.line_order);
        EXPECT_FALSE(layout.compression.empty());
        // Bytes the header parser cannot read fall back to the row.
        const std::vector<std::uint8_t> junk = {1, 2, 3};
        EXPECT_EQ(file_layout(f, junk).line_order, f.line_order);
        EXPECT_EQ(file_layout(f, junk).compression, f.compression);
    }
    const std::vector<std::uint8_t> tifu =
        write_to_memory(*find_format("tifu"), test::sample_image(T::kRgba, 3, 2));
    EXPECT_EQ(file_layout(*find_format("tifu"), tifu).compression, "--");
}

TEST(Registry, HeadersThatStateTheOtherLineOrderAreBelieved) {
    // Targa: bit 5 of the image descriptor (byte 17) puts the first row at the top.
    std::vector<std::uint8_t> tga =
        write_to_memory(*find_format("tga"), test::sample_image(T::kRgba, 3, 2));
    EXPECT_EQ(file_layout(*find_format("tga"), tga).line_order, LineOrder::kBottomUp);
    tga[17] |= 0x20;
    EXPECT_EQ(file_layout(*find_format("tga"), tga).line_order, LineOrder::kTopDown);
    EXPECT_EQ(file_layout(*find_format("tga"), tga).compression, "--");
    // BMP: a negative height (bytes 22-25, little-endian) means top to bottom.
    std::vector<std::uint8_t> bmp =
        write_to_memory(*find_format("bmp"), test::sample_image(T::kRgb, 3, 2));
    const FileLayout stored = file_layout(*find_format("bmp"), bmp);
    EXPECT_EQ(stored.line_order, LineOrder::kBottomUp);
    const std::int32_t height = -2;
    for (int k = 0; k < 4; ++k)
        bmp[22 + static_cast<std::size_t>(k)] =
            static_cast<std::uint8_t>(static_cast<std::uint32_t>(height) >> (8 * k));
    EXPECT_EQ(file_layout(*find_format("bmp"), bmp).line_order, LineOrder::kTopDown);
    EXPECT_EQ(file_layout(*find_format("bmp"), bmp).compression, stored.compression);
}

}  // namespace
}  // namespace fbtrace::output
