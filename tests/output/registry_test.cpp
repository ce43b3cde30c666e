// Tests of the format registry: its table, look-ups, detection, and a walk that round-trips
// every (format, type) pair it lists through the writer and the reader.
#include "output/formats/format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "tests/support/test_support.h"

namespace fbtrace::output {
namespace {

using T = fb::DataTypeId;

/// The type a reader returns for a written type where the file cannot tell them apart.
fb::DataTypeId read_back_type(fb::DataTypeId written) {
    // st stores coverage and a_fp alike (magic 15).
    return written == T::kCoverage ? T::kAFp : written;
}

/// The one frame size of a format that holds only one (Quantel), or {0, 0}.
std::pair<int, int> fixed_size(std::string_view keyword) {
    if (keyword == "qntpal") return {720, 576};
    if (keyword == "qntntsc") return {720, 486};
    return {0, 0};
}

/// A smooth image for lossy formats: gradients that 4:2:2 chroma keeps to within a level.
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
                            "rla",     "rlb",    "pic",     "Zpic", "alias", "rgb", "iff",
                            "picture", "qntpal", "qntntsc", "ct",   "st",    "vt",  "wt",
                            "zt",      "nt",     "mt",      "tt",   "bit",   "ht",  "null"}));
}

TEST(Registry, EveryRowIsWellFormed) {
    std::set<std::string_view> extensions;
    for (const FormatDesc& f : formats()) {
        SCOPED_TRACE(std::string(f.keyword));
        EXPECT_FALSE(f.types.empty());
        EXPECT_EQ(std::set<T>(f.types.begin(), f.types.end()).size(), f.types.size());
        EXPECT_NE(f.write, nullptr);
        EXPECT_FALSE(f.compression.empty());
        EXPECT_FALSE(f.description.empty());
        EXPECT_GT(f.max_dimension, 0);
        EXPECT_FALSE(f.multi_type);
        EXPECT_EQ(f.read != nullptr, f.sniff != nullptr);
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
    EXPECT_EQ(accepted_list(*ct), "rgba, rgba_16, rgba_fp");
    EXPECT_EQ(accepted_list(*find_format("st")), "a, a_16, a_fp, coverage");
    EXPECT_EQ(default_type(*find_format("zt")), T::kZ);
    EXPECT_EQ(default_type(*find_format("ht")), T::kRgbe);
    EXPECT_EQ(find_format("CT"), nullptr);  // keywords are case-sensitive, as in mental ray
    EXPECT_EQ(find_format("xyz"), nullptr);
    const FormatDesc* null = find_format("null");
    ASSERT_NE(null, nullptr);
    for (const fb::DataTypeDesc& d : fb::data_types())
        EXPECT_TRUE(accepts(*null, d.id)) << d.name;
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
    EXPECT_NE(table.find("mental images depth map (8)"), std::string::npos);
    EXPECT_NE(table.find("any"), std::string::npos);
    EXPECT_NE(table.find("null, deleted on close, write only"), std::string::npos);
}

// Every pair of the registry: write, detect, read back, same typed image. Files go to disk: a
// Zpic is read with the size of the .pic of the same name beside it. Quantel frames have one
// size and are lossy (4:2:2 Y'CbCr): a gradient comes back within 2 levels on average.
TEST(Registry, EveryFormatRoundTripsEveryTypeItAccepts) {
    const std::vector<std::pair<int, int>> sizes = {{1, 1}, {3, 5}, {257, 3}};
    int pairs = 0;
    for (const FormatDesc& f : formats()) {
        if (!f.read) continue;
        const std::pair<int, int> fixed = fixed_size(f.keyword);
        const bool lossy = fixed.first != 0;
        for (T t : f.types) {
            for (auto [w, h] : lossy ? std::vector<std::pair<int, int>>{fixed} : sizes) {
                std::string trace(f.keyword);
                trace += ' ';
                trace += fb::data_type(t).name;
                trace += ' ' + std::to_string(w) + 'x' + std::to_string(h);
                SCOPED_TRACE(trace);
                const fb::TypedImage im =
                    lossy ? gradient(t, w, h)
                          : test::sample_image(t, w, h, static_cast<unsigned>(w * h));
                const std::vector<std::uint8_t> bytes = write_to_memory(f, im);
                test::TempDir dir;
                const std::string path = (dir / ("image." + std::string(f.extensions.front())));
                test::write_text(path, std::string(bytes.begin(), bytes.end()));
                if (f.keyword == "Zpic") {
                    const std::vector<std::uint8_t> pic =
                        write_to_memory(*find_format("pic"), test::sample_image(T::kRgba, w, h));
                    test::write_text(dir / "image.pic", std::string(pic.begin(), pic.end()));
                }
                EXPECT_EQ(detect_format(bytes, path), &f);
                std::string error;
                const std::optional<fb::TypedImage> back = f.read(bytes, path, error);
                ASSERT_TRUE(back) << error;
                EXPECT_EQ(back->type, read_back_type(t));
                EXPECT_EQ(back->width, w);
                EXPECT_EQ(back->height, h);
                if (!lossy) {
                    EXPECT_EQ(back->bytes, im.bytes);
                    continue;
                }
                ASSERT_EQ(back->bytes.size(), im.bytes.size());
                double error_sum = 0;
                for (std::size_t i = 0; i < im.bytes.size(); ++i)
                    error_sum += std::abs(int{back->bytes[i]} - int{im.bytes[i]});
                EXPECT_LE(error_sum / static_cast<double>(im.bytes.size()), 2.0);
            }
            ++pairs;
        }
    }
    // rla 2, rlb, pic, Zpic, alias, rgb 4, iff 4, qntpal, qntntsc; ct 3, st 4, vt, wt, zt, nt,
    // mt, tt, bit, ht (picture has no reader).
    EXPECT_EQ(pairs, 31);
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
    EXPECT_EQ(detect_format(junk, "x.png"), nullptr);
}

}  // namespace
}  // namespace fbtrace::output
