// End-to-end tests of build/fbinfo and build/fbsheet: the figures fbinfo prints for files the
// registry writes (size, type, line order, statistics of known images), its errors, and the
// contact sheet of a rendered demo (size, determinism, no-hit and label colours); and that the
// write benchmark runs through the whole registry (its figures are not checked).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "output/byte_sink.h"
#include "output/formats/format.h"
#include "tests/support/test_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;
using T = fb::DataTypeId;

std::string tool(const std::string& name, const std::string& args) {
    return test::shell_quote((test::binary_dir() / name).string()) + " " + args;
}

std::string q(const fs::path& p) {
    return test::shell_quote(p.string());
}

/// Writes `image` as `format` to `path` with the registry's writer.
void write_file(const fs::path& path, std::string_view format, const fb::TypedImage& image) {
    const output::FormatDesc* f = output::find_format(format);
    ASSERT_NE(f, nullptr) << format;
    output::ByteSink sink;
    ASSERT_TRUE(f->write(image, {}, sink)) << sink.error();
    test::write_text(path, std::string(sink.bytes().begin(), sink.bytes().end()));
}

/// The lines of `text` after the first one that starts with `header`, up to a blank line.
std::vector<std::string> block_of(const std::string& text, const std::string& header) {
    std::istringstream in(text);
    std::vector<std::string> out;
    bool inside = false;
    for (std::string line; std::getline(in, line);) {
        if (!inside) {
            inside = line.rfind(header, 0) == 0;
            continue;
        }
        if (line.empty()) break;
        out.push_back(line);
    }
    return out;
}

/// The whitespace-separated words of the block's line whose first word is `first`.
std::vector<std::string> row(const std::vector<std::string>& block, const std::string& first) {
    for (const std::string& line : block) {
        std::istringstream in(line);
        std::vector<std::string> w;
        for (std::string s; in >> s;)
            w.push_back(s);
        if (!w.empty() && w[0] == first) return w;
    }
    ADD_FAILURE() << "no line starting with " << first;
    return {};
}

bool has_line(const std::vector<std::string>& block, const std::string& line) {
    for (const std::string& l : block)
        if (l == line) return true;
    return false;
}

/// Every one of `lines` is a line of `block` (`out`: the whole output, for the message).
void expect_lines(const std::vector<std::string>& block, const std::vector<std::string>& lines,
                  const std::string& out) {
    for (const std::string& line : lines)
        EXPECT_TRUE(has_line(block, line)) << "missing \"" << line << "\" in\n" << out;
}

/// 4 × 2 float colour: R = 0/7 … 7/7, G = 0.25 with one NaN, B = 0.5 with one +Inf, A = 1.
fb::TypedImage known_colour() {
    fb::TypedImage im;
    im.allocate(T::kRgbaFp, 4, 2);
    for (int p = 0; p < 8; ++p) {
        const int x = p % 4, y = p / 4;
        im.set_float(x, y, 0, float(p) / 7.0f);
        im.set_float(x, y, 1, p == 3 ? NAN : 0.25f);
        im.set_float(x, y, 2, p == 5 ? INFINITY : 0.5f);
        im.set_float(x, y, 3, 1.0f);
    }
    return im;
}

fb::TypedImage known_depth() {
    const float z[8] = {0, 0, 1.5f, 2, 2.5f, 3, 0, 4};
    fb::TypedImage im;
    im.allocate(T::kZ, 4, 2);
    for (int p = 0; p < 8; ++p)
        im.set_float(p % 4, p / 4, 0, z[p]);
    return im;
}

fb::TypedImage known_labels() {
    const std::uint32_t tag[8] = {0, 0, 7, 7, 7, 3, 3, 70000};
    fb::TypedImage im;
    im.allocate(T::kTag, 4, 2);
    for (int p = 0; p < 8; ++p)
        im.set_uint(p % 4, p / 4, 0, tag[p]);
    return im;
}

TEST(Tools, FbinfoPrintsFormatSizeTypeAndLineOrder) {
    test::TempDir dir;
    write_file(dir / "c.ct", "ct", test::sample_image(T::kRgba16, 5, 3));
    write_file(dir / "d.zt", "zt", known_depth());
    write_file(dir / "p.png", "png", test::sample_image(T::kRgb, 7, 2));
    write_file(dir / "t.tga", "tga", test::sample_image(T::kRgba, 2, 9));
    const auto r = test::run(tool("fbinfo", q(dir / "c.ct") + " " + q(dir / "d.zt") + " " +
                                                q(dir / "p.png") + " " + q(dir / "t.tga")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto ct = block_of(r.out, (dir / "c.ct").string());
    expect_lines(ct,
                 {"  resolution  5 x 3", "  type        rgba_16 (colour)",
                  "  components  4: R G B A", "  bits        16 per component (16-bit unsigned)",
                  "  line order  bottom-to-top", "  compression --"},
                 r.out);
    // The mental images header (8 bytes) and 5 × 3 pixels of 4 16-bit components.
    EXPECT_TRUE(has_line(ct, "  file size   " + std::to_string(8 + 5 * 3 * 4 * 2) + " bytes"))
        << r.out;
    EXPECT_EQ(row(ct, "format").at(1), "ct");
    const auto zt = block_of(r.out, (dir / "d.zt").string());
    expect_lines(zt, {"  type        z (depth)", "  bits        32 per component (32-bit float)"},
                 r.out);
    const auto png = block_of(r.out, (dir / "p.png").string());
    expect_lines(png,
                 {"  line order  top-to-bottom", "  resolution  7 x 2", "  components  3: R G B"},
                 r.out);
    const auto tga = block_of(r.out, (dir / "t.tga").string());
    expect_lines(tga, {"  line order  bottom-to-top", "  resolution  2 x 9"}, r.out);
}

TEST(Tools, FbinfoListsEveryLayerOfAnExrFile) {
    test::TempDir dir;
    const fb::TypedImage z = known_depth();
    const fb::TypedImage tag = known_labels();
    const fb::TypedImage colour = test::sample_image(T::kRgbaH, 4, 2);
    std::vector<output::Layer> layers(3);
    layers[0].image = &colour;
    layers[1].buffer = fb::BufferId::kZ;
    layers[1].mode = fb::Interp::kLast;
    layers[1].image = &z;
    layers[2].buffer = fb::BufferId::kTag;
    layers[2].mode = fb::Interp::kLast;
    layers[2].image = &tag;
    const output::FormatDesc* exr = output::find_format("exr");
    output::ByteSink sink;
    ASSERT_TRUE(exr->write_layers(layers, {}, sink)) << sink.error();
    test::write_text(dir / "all.exr", std::string(sink.bytes().begin(), sink.bytes().end()));
    const auto r = test::run(tool("fbinfo", "-p " + q(dir / "all.exr")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto b = block_of(r.out, (dir / "all.exr").string());
    expect_lines(
        b,
        {"  layers      3", "  line order  top-to-bottom", "  layer \"RGBA\"", "  layer \"Z\"",
         "  layer \"tag\"", "    type        rgba_h (colour)", "    type        z (depth)",
         "    type        tag (label)", "    bits        16 per component (16-bit half float)",
         "    hits 5 (depth 1.5 .. 4), no hit (z = 0) 3, invalid 0",
         "    distinct labels 3, no hit (0) 2"},
        r.out);
}

TEST(Tools, FbinfoStatisticsOfKnownImages) {
    test::TempDir dir;
    write_file(dir / "c.ct", "ct", known_colour());
    write_file(dir / "d.zt", "zt", known_depth());
    write_file(dir / "t.tt", "tt", known_labels());
    const auto r = test::run(
        tool("fbinfo", "-p " + q(dir / "c.ct") + " " + q(dir / "d.zt") + " " + q(dir / "t.tt")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto c = block_of(r.out, (dir / "c.ct").string());
    EXPECT_TRUE(has_line(c, "  type        rgba_fp (colour)")) << r.out;
    // channel min max mean stddev NaN Inf
    const auto red = row(c, "R");
    ASSERT_EQ(red.size(), 7u) << r.out;
    EXPECT_DOUBLE_EQ(std::stod(red[1]), 0.0);
    EXPECT_DOUBLE_EQ(std::stod(red[2]), 1.0);
    EXPECT_NEAR(std::stod(red[3]), 0.5, 1e-6);
    EXPECT_NEAR(std::stod(red[4]), std::sqrt(5.25) / 7.0, 1e-6);  // deviation of 0..7, / 7
    EXPECT_EQ(red[5], "0");
    const auto green = row(c, "G");
    ASSERT_EQ(green.size(), 7u);
    EXPECT_EQ(green[5], "1");  // one NaN
    EXPECT_EQ(green[6], "0");
    EXPECT_NEAR(std::stod(green[3]), 0.25, 1e-6);
    const auto blue = row(c, "B");
    ASSERT_EQ(blue.size(), 7u);
    EXPECT_EQ(blue[5], "0");
    EXPECT_EQ(blue[6], "1");  // one +Inf
    // The histogram: 16 bins whose counts and the 2 pixels with a non-finite luminance (the NaN
    // and the Inf pixel) make up the 8 pixels.
    std::size_t header = 0;
    for (; header < c.size(); ++header)
        if (c[header].find("luminance (Rec.709) histogram, 16 bins") != std::string::npos) break;
    ASSERT_LT(header, c.size()) << r.out;
    EXPECT_NE(c[header].find("2 not finite"), std::string::npos) << c[header];
    std::size_t total = 0;
    ASSERT_GE(c.size(), header + 17);
    for (std::size_t k = header + 1; k <= header + 16; ++k) {
        std::istringstream in(c[k]);
        double lo = 0;
        std::size_t n = 0;
        ASSERT_TRUE(in >> lo >> n) << c[k];
        total += n;
    }
    EXPECT_EQ(total, 6u);
    const auto d = block_of(r.out, (dir / "d.zt").string());
    EXPECT_TRUE(has_line(d, "  hits 5 (depth 1.5 .. 4), no hit (z = 0) 3, invalid 0")) << r.out;
    const auto t = block_of(r.out, (dir / "t.tt").string());
    EXPECT_TRUE(has_line(t, "  distinct labels 3, no hit (0) 2")) << r.out;
    const auto top = row(t, "label");  // the first, most frequent label
    ASSERT_EQ(top.size(), 4u);
    EXPECT_EQ(top[1], "7");
    EXPECT_EQ(top[2], "3");
    const auto tag = row(t, "tag");
    ASSERT_EQ(tag.size(), 5u);  // integers: no NaN and Inf columns
    EXPECT_EQ(tag[2], "70000");
}

TEST(Tools, FbinfoNamesEveryFileItCannotReadAndGoesOn) {
    test::TempDir dir;
    write_file(dir / "good.zt", "zt", known_depth());
    const std::vector<std::uint8_t> whole = test::read_bytes(dir / "good.zt");
    test::write_text(dir / "cut.zt", std::string(whole.begin(), whole.begin() + 20));
    const auto r = test::run(
        tool("fbinfo", q(dir / "missing.ct") + " " + q(dir / "cut.zt") + " " + q(dir / "good.zt")));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find((dir / "missing.ct").string() + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find((dir / "cut.zt").string() + ": "), std::string::npos) << r.err;
    EXPECT_TRUE(has_line(block_of(r.out, (dir / "good.zt").string()), "  resolution  4 x 2"))
        << r.out;
    EXPECT_EQ(test::run(tool("fbinfo", "")).exit_code, 2);
    EXPECT_EQ(test::run(tool("fbinfo", "--bogus " + q(dir / "good.zt"))).exit_code, 2);
}

/// The demo rendered small into `dir`.
void render_demo(const test::TempDir& dir) {
    const auto r =
        test::run(tool("fbtrace", q(test::source_dir() / "scenes/demo.mi") +
                                      " --quiet --resolution 48 32 --outdir " + q(dir.path())));
    ASSERT_EQ(r.exit_code, 0) << r.err;
}

std::optional<fb::TypedImage> read_png(const fs::path& p) {
    std::string error;
    const auto image = output::find_format("png")->read(test::read_bytes(p), p.string(), error);
    EXPECT_TRUE(image) << error;
    return image;
}

std::optional<fb::TypedImage> read_any(const fs::path& p) {
    const std::vector<std::uint8_t> bytes = test::read_bytes(p);
    const output::FormatDesc* f = output::detect_format(bytes, p.string());
    if (!f || !f->read) return std::nullopt;
    std::string error;
    return f->read(bytes, p.string(), error);
}

/// The colour at (x, y) of an 8-bit rgb image, y counted from the top.
std::array<int, 3> colour_at(const fb::TypedImage& im, int x, int y_from_top) {
    const int y = im.height - 1 - y_from_top;
    return {int(im.uint_at(x, y, 0)), int(im.uint_at(x, y, 1)), int(im.uint_at(x, y, 2))};
}

TEST(Tools, FbsheetOfTheDemoFolder) {
    test::TempDir dir, out;
    render_demo(dir);
    const fs::path sheet = out / "sheet.png";
    const auto r = test::run(tool("fbsheet", q(dir.path()) + " -o " + q(sheet)));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // 16 files, 22 pictures (cryptomatte.exr holds RGBA and three Cryptomatte layers, each drawn
    // twice): 5 × 5 cells of 48 pixels (the images' width) plus 6-pixel margins; each row a
    // 32-pixel picture and a 20-pixel caption.
    const auto im = read_png(sheet);
    ASSERT_TRUE(im);
    EXPECT_EQ(im->type, T::kRgb);
    EXPECT_EQ(im->width, 5 * (48 + 6) + 6);
    EXPECT_EQ(im->height, 5 * (32 + 20 + 6) + 6);
    // An independent reader agrees on the size.
    const auto info = test::run("timeout 60 iinfo " + q(sheet));
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_TRUE(std::regex_search(info.out, std::regex(R"(: +276 x +296, 3 channel)"))) << info.out;
    // Same input, same bytes.
    const fs::path again = out / "again.png";
    ASSERT_EQ(test::run(tool("fbsheet", q(dir.path()) + " -o " + q(again))).exit_code, 0);
    EXPECT_EQ(test::read_bytes(sheet), test::read_bytes(again));
    // Nothing but the sheet in the output folder (no temporary left behind).
    int entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(out.path()))
        ++entries;
    EXPECT_EQ(entries, 2);
}

TEST(Tools, FbsheetMarksNoHitAndGivesLabelsDistinctColours) {
    test::TempDir dir, out;
    render_demo(dir);
    const fs::path sheet = out / "pair.png";
    const auto r = test::run(tool("fbsheet", q(dir / "depth.zt") + " " + q(dir / "label.tt") +
                                                 " --columns 2 -o " + q(sheet)));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto im = read_png(sheet);
    const auto z = read_any(dir / "depth.zt");
    const auto tag = read_any(dir / "label.tt");
    ASSERT_TRUE(im && z && tag);
    ASSERT_EQ(im->width, 2 * (48 + 6) + 6);
    // Cell k's picture starts at (6 + 54 k, 6); the images are drawn 1:1, top row first.
    int no_hit = 0, hit = 0;
    std::map<std::uint32_t, std::array<int, 3>> colour_of;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 48; ++x) {
            const int from_top = 31 - y;
            const auto depth_colour = colour_at(*im, 6 + x, 6 + from_top);
            if (z->float_at(x, y, 0) == 0) {
                EXPECT_EQ(depth_colour, (std::array<int, 3>{40, 70, 190})) << x << "," << y;
                ++no_hit;
            } else {
                EXPECT_NE(depth_colour, (std::array<int, 3>{40, 70, 190})) << x << "," << y;
                EXPECT_EQ(depth_colour[0], depth_colour[1]);  // a grey ramp
                ++hit;
            }
            const std::uint32_t label = tag->uint_at(x, y, 0);
            const auto label_colour = colour_at(*im, 6 + 54 + x, 6 + from_top);
            if (label == 0) {
                EXPECT_EQ(label_colour, (std::array<int, 3>{0, 0, 0}));
            }
            const auto [it, fresh] = colour_of.emplace(label, label_colour);
            EXPECT_EQ(it->second, label_colour) << "label " << label;  // one colour per label
        }
    EXPECT_GT(no_hit, 0);  // the demo's sky
    EXPECT_GT(hit, 0);
    ASSERT_GE(colour_of.size(), 3u);
    std::set<std::array<int, 3>> distinct;
    for (const auto& [label, c] : colour_of)
        distinct.insert(c);
    EXPECT_EQ(distinct.size(), colour_of.size());
}

TEST(Tools, FbsheetRefusesBadInputAndWritesNothing) {
    test::TempDir dir, out;
    write_file(dir / "good.zt", "zt", known_depth());
    test::write_text(dir / "junk.ct", "not an image");
    const fs::path sheet = out / "sheet.png";
    const auto missing = test::run(
        tool("fbsheet", q(dir / "good.zt") + " " + q(dir / "nope.ct") + " -o " + q(sheet)));
    EXPECT_EQ(missing.exit_code, 2);
    EXPECT_NE(missing.err.find((dir / "nope.ct").string() + ": "), std::string::npos)
        << missing.err;
    const auto junk = test::run(tool("fbsheet", q(dir / "junk.ct") + " -o " + q(sheet)));
    EXPECT_EQ(junk.exit_code, 2);
    EXPECT_NE(junk.err.find((dir / "junk.ct").string() + ": "), std::string::npos) << junk.err;
    EXPECT_EQ(test::run(tool("fbsheet", q(dir / "good.zt"))).exit_code, 2);  // no -o
    EXPECT_EQ(test::run(tool("fbsheet", "-o " + q(sheet))).exit_code, 2);    // no input
    EXPECT_EQ(test::run(tool("fbsheet", q(dir / "good.zt") + " --size 0 -o " + q(sheet))).exit_code,
              2);
    EXPECT_EQ(test::run(tool("fbsheet", q(out.path()) + " -o " + q(sheet))).exit_code, 2);
    EXPECT_TRUE(fs::is_empty(out.path()));
    // The good file alone makes a sheet.
    EXPECT_EQ(test::run(tool("fbsheet", q(dir / "good.zt") + " -o " + q(sheet))).exit_code, 0);
    EXPECT_TRUE(fs::exists(sheet));
}

// build/fbbench --write has a row for every format: a figure or the reason it was not written
// (picture refuses every image). Only completeness is checked, never a time.
TEST(Tools, WriteBenchmarkCoversEveryFormat) {
    test::TempDir dir;
    const auto r = test::run(tool("fbbench", "--write --repeats 1 --dir " + q(dir.path())));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::map<std::string, std::string> row;
    std::istringstream lines(r.out);
    std::string line;
    while (std::getline(lines, line)) {
        std::istringstream fields(line);
        std::string keyword, type, rest;
        if (fields >> keyword >> type && std::getline(fields, rest)) row[keyword] = rest;
    }
    for (const output::FormatDesc& f : output::formats()) {
        if (f.keyword == "null") continue;
        const std::string k(f.keyword);
        ASSERT_TRUE(row.count(k)) << k << " missing from:\n" << r.out;
        if (k == "picture")
            EXPECT_NE(row[k].find("not written"), std::string::npos) << row[k];
        else
            EXPECT_EQ(row[k].find("not written"), std::string::npos) << k << ": " << row[k];
    }
    EXPECT_TRUE(fs::is_empty(dir.path()));  // every benchmark file is removed
}

}  // namespace
}  // namespace fbtrace
