// Issue 17, deliver 4 and acceptance 2-3: fbview's page in Debian's headless Chromium, driven
// through the DevTools protocol (tests/browser/probe_page.py). The probe's values are checked
// against the files as fbtrace's own readers decode them: a label above 2^24, a no-hit depth,
// a `+z` that left out no-hit samples, a coverage tie, the stored bytes of an 8-bit file, and
// where an undersampled frame's pixels took their values from. No request may leave the page.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "framebuffers/convert.h"
#include "tests/e2e/e2e_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;

using Flat = std::map<std::string, std::string>;

/// How docs/interpolation-page.html was rendered (shown on the page; docs/interpolation.md).
constexpr std::string_view kInterpolationCommand =
    "build/fbtrace scenes/interpolation.mi --outdir out/interpolation --keep-samples "
    "out/interpolation/samples.fbs";

fs::path browser_dir() {
    return test::source_dir() / "tests/browser";
}

std::string tool(const std::string& name) {
    return test::shell_quote((test::binary_dir() / name).string());
}

// Chromium and Python, or the reason the test cannot run.
std::string missing_browser() {
    if (test::run("command -v chromium").exit_code != 0) return "chromium (apt chromium)";
    if (test::run("command -v python3").exit_code != 0) return "python3 (apt python3)";
    return "";
}

// KEY<TAB>VALUE lines; `request` and `console_error` lines are numbered (request.0, ...).
Flat read_flat(const fs::path& p) {
    Flat flat;
    std::istringstream in(test::read_text(p));
    std::string line;
    std::map<std::string, int> counts;
    while (std::getline(in, line)) {
        const std::size_t tab = line.find('\t');
        if (tab == std::string::npos) continue;
        std::string key = line.substr(0, tab);
        if (key == "request" || key == "console_error")
            key.append(".").append(std::to_string(counts[key]++));
        flat[key] = line.substr(tab + 1);
    }
    return flat;
}

std::vector<std::string> words(const std::string& s) {
    std::istringstream in(s);
    std::vector<std::string> out;
    for (std::string w; in >> w;)
        out.push_back(w);
    return out;
}

std::string at(const Flat& flat, const std::string& key) {
    const auto it = flat.find(key);
    EXPECT_NE(it, flat.end()) << "the page shows no " << key;
    return it == flat.end() ? std::string("(missing)") : it->second;
}

// The values the page shows for (x, y) of `file` equal the file's as fbtrace reads it: floats
// to the bit, labels as integers, a depth of 0 as "no hit", and the stored integers of an
// integer format in hex.
void expect_file_values(const Flat& flat, int probe, const fs::path& file, int x, int y) {
    const std::string key = std::to_string(probe) + ".file." + file.filename().string();
    const fb::TypedImage image = test::read_image(file);
    std::string error;
    const auto plane = fb::to_plane(image, error);
    ASSERT_TRUE(plane) << error;
    const std::vector<std::string> shown = words(at(flat, key + ".value"));
    const bool depth = fb::data_type(image.type).semantic == fb::Semantic::kDepth;
    const std::size_t i = plane->index(image.width, x, y);
    if (depth && plane->values[i] == 0.0f) {
        EXPECT_EQ(at(flat, key + ".value"), "no hit") << key;
        return;
    }
    ASSERT_EQ(shown.size(), static_cast<std::size_t>(plane->components)) << key;
    for (int c = 0; c < plane->components; ++c) {
        const std::size_t k = i + static_cast<std::size_t>(c);
        if (plane->integer) {
            EXPECT_EQ(shown[c], std::to_string(plane->labels[k])) << key << " component " << c;
        } else {
            const float v = std::strtof(shown[c].c_str(), nullptr);
            EXPECT_EQ(std::memcmp(&v, &plane->values[k], 4), 0)
                << key << " component " << c << ": page " << shown[c] << ", file "
                << plane->values[k];
        }
    }
    const fb::ComponentType ct = image.component();
    if (ct != fb::ComponentType::kU8 && ct != fb::ComponentType::kU16) return;
    const std::vector<std::string> stored = words(at(flat, key + ".stored"));
    ASSERT_EQ(stored.size(), static_cast<std::size_t>(image.components())) << key;
    for (int c = 0; c < image.components(); ++c)
        EXPECT_EQ(std::strtoul(stored[c].c_str(), nullptr, 16), image.uint_at(x, y, c))
            << key << " stored component " << c << ": " << stored[c];
}

// No request left the page: the page itself and its data: images only.
void expect_offline(const Flat& flat, const fs::path& page) {
    int requests = 0;
    for (const auto& [key, url] : flat) {
        if (key.rfind("request.", 0) == 0) {
            ++requests;
            const bool self = url.rfind("file://", 0) == 0 &&
                              url.find(page.filename().string()) != std::string::npos;
            EXPECT_TRUE(self || url.rfind("data:", 0) == 0) << "the page requested " << url;
        }
        if (key.rfind("console_error.", 0) == 0) ADD_FAILURE() << "console error: " << url;
    }
    EXPECT_GT(requests, 0);
}

// Runs the probes (a JSON list) on `page` in Chromium; the flat result.
Flat probe(const test::TempDir& dir, const fs::path& page, const std::string& probes,
           const std::string& extra = "") {
    test::write_text(dir / "probes.json", probes);
    const auto r = test::run(
        "python3 " + test::shell_quote((browser_dir() / "probe_page.py").string()) + " " +
        test::shell_quote(page.string()) + " " + test::shell_quote((dir / "probes.json").string()) +
        " " + test::shell_quote((dir / "out.txt").string()) +
        // Generous waits: the suite runs tests side by side on two cores.
        " --flat --timeout 120 --probe-timeout 60 " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? read_flat(dir / "out.txt") : Flat{};
}

std::string probe_json(const std::string& group, int x, int y, const char* via) {
    return "{\"group\":\"" + group + "\",\"x\":" + std::to_string(x) +
           ",\"y\":" + std::to_string(y) + ",\"via\":\"" + via + "\"}";
}

TEST(Browser, TheProbeShowsEachFilesExactValueAndTheSamplesEachRuleCombined) {
    if (const std::string m = missing_browser(); !m.empty()) FB_MISSING(m);
    const test::TempDir dir;
    const fs::path out = dir / "render";
    fs::create_directories(out);
    auto r = test::render(browser_dir() / "probe.mi", out,
                          "--keep-samples " + test::shell_quote((out / "samples.fbs").string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fs::path page = dir / "page.html";
    r = test::run(tool("fbview") + " " + test::shell_quote(out.string()) + " -o " +
                  test::shell_quote(page.string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;

    // Pixels (y from the bottom): 0 the coverage tie, 1 half card half nothing, 2 nothing,
    // 3 reached by the arrow keys, 4 an unsampled pixel of the coarse frame, 5 the near card's
    // corner under a filter 3 pixels wide.
    const Flat flat = probe(dir, page,
                            "[" + probe_json("cam_i", 16, 4, "fragment") + "," +
                                probe_json("cam_i", 10, 8, "fragment") + "," +
                                probe_json("cam_i", 10, 20, "fragment") + "," +
                                probe_json("cam_i", 13, 6, "keys") + "," +
                                probe_json("coarse_i", 6, 6, "fragment") + "," +
                                probe_json("wide_i", 16, 8, "fragment") + "]");
    ASSERT_FALSE(flat.empty());
    expect_offline(flat, page);
    const std::vector<std::pair<int, int>> pixels = {{16, 4}, {10, 8}, {10, 20}, {13, 6}};
    for (int k = 0; k < 4; ++k) {
        const std::string p = std::to_string(k);
        EXPECT_EQ(at(flat, p + ".pos.x"), std::to_string(pixels[k].first));
        EXPECT_EQ(at(flat, p + ".pos.y"), std::to_string(pixels[k].second));
        // The link to share: the pixel is in the fragment.
        EXPECT_EQ(at(flat, p + ".hash"), "#group=cam_i&x=" + std::to_string(pixels[k].first) +
                                             "&y=" + std::to_string(pixels[k].second));
        for (const char* file : {"rgba.png", "rgba_minus.ct", "z_minus.zt", "z_plus.zt",
                                 "n_plus.nt", "tag_minus.tt", "tag_plus.tt", "coverage.st"})
            expect_file_values(flat, k, out / file, pixels[k].first, pixels[k].second);
    }

    // The coverage tie: 8 samples of each card; the nearer wins though its label is smaller.
    // Neither label is a float32 (16777217 and 16777219 are not), and both arrive exactly.
    EXPECT_EQ(at(flat, "0.file.coverage.st.value"), "0.5");
    EXPECT_EQ(at(flat, "0.rule.majority"), "16777217");
    EXPECT_EQ(at(flat, "0.file.tag_minus.tt.value"), "16777217");
    EXPECT_EQ(at(flat, "0.file.tag_plus.tt.value"), "16777219");
    EXPECT_EQ(at(flat, "0.rule.+tag"), "16777219");
    int near = 0, far = 0;
    for (int j = 0; j < 16; ++j) {
        const std::string tag = at(flat, "0.sample." + std::to_string(j) + ".column.tag");
        near += tag == "16777217";
        far += tag == "16777219";
    }
    EXPECT_EQ(near, 8);
    EXPECT_EQ(far, 8);

    // +z left out the 8 samples that hit nothing: they are marked, and the rule is the mean
    // of the others (5, not 2.5).
    double hits = 0, sum = 0;
    int left_out = 0;
    for (int j = 0; j < 16; ++j) {
        const std::string s = "1.sample." + std::to_string(j);
        const std::string z = at(flat, s + ".column.z");
        const std::string excluded = at(flat, s + ".excluded");
        if (z == "0") {
            ++left_out;
            EXPECT_NE(excluded.find("+z"), std::string::npos) << s << " " << excluded;
        } else {
            EXPECT_EQ(excluded.find("+z"), std::string::npos) << s << " " << excluded;
            sum += std::strtod(z.c_str(), nullptr);
            ++hits;
        }
    }
    EXPECT_EQ(left_out, 8);
    EXPECT_EQ(at(flat, "1.rule.+z"), at(flat, "1.file.z_plus.zt.value"));
    EXPECT_EQ(std::strtof(at(flat, "1.rule.+z").c_str(), nullptr), static_cast<float>(sum / hits));
    EXPECT_EQ(at(flat, "1.file.coverage.st.value"), "0.5");

    // Nothing there: a no-hit depth, and no label.
    EXPECT_EQ(at(flat, "2.file.z_minus.zt.value"), "no hit");
    EXPECT_EQ(at(flat, "2.file.tag_plus.tt.value"), "0");

    // The coarse frame's pixel (6, 6) has no sample: `-` values copy the nearest sampled
    // pixel, `+` values bridge its lattice cell's corners.
    const std::string nearest = at(flat, "4.padding.nearest");
    EXPECT_EQ(at(flat, "4.no_samples"), "false");
    ASSERT_EQ(words(nearest).size(), 2u) << nearest;
    const int nx = std::stoi(words(nearest)[0]), ny = std::stoi(words(nearest)[1]);
    const fb::TypedImage coarse = test::read_image(out / "coarse_z_minus.zt");
    EXPECT_EQ(coarse.float_at(6, 6, 0), coarse.float_at(nx, ny, 0));
    expect_file_values(flat, 4, out / "coarse_z_minus.zt", 6, 6);
    expect_file_values(flat, 4, out / "coarse_tag_minus.tt", 6, 6);
    double weights = 0;
    std::istringstream corners(at(flat, "4.padding.corners"));
    for (std::string c; std::getline(corners, c, ';');) {
        const std::vector<std::string> w = words(c);
        ASSERT_EQ(w.size(), 3u) << c;
        weights += std::strtod(w[2].c_str(), nullptr);
    }
    EXPECT_NEAR(weights, 1.0, 1e-6);

    // The wide filter: the pixel's own 4 samples and its neighbours' in the support, each with
    // its weight; the weighted mean of their colours is the file's +rgba.
    expect_file_values(flat, 5, out / "wide_rgba_plus.ct", 16, 8);
    int own = 0, support = 0;
    double sum_w = 0, sum_r = 0;
    for (int j = 0;; ++j) {
        const std::string s = "5.sample." + std::to_string(j);
        if (!flat.count(s + ".index")) break;
        const bool outside = at(flat, s + ".classes").find("support") != std::string::npos;
        (outside ? support : own) += 1;
        const double w = std::strtod(at(flat, s + ".weight").c_str(), nullptr);
        sum_w += w;
        sum_r += w * std::strtod(words(at(flat, s + ".column.rgba"))[0].c_str(), nullptr);
    }
    EXPECT_EQ(own, 4);
    // A Gaussian 3 pixels wide reaches 1.5 pixels from the centre: the 3 x 3 pixels around it.
    EXPECT_EQ(support, 3 * 3 * 4 - 4);
    const float red =
        std::strtof(words(at(flat, "5.file.wide_rgba_plus.ct.value"))[0].c_str(), nullptr);
    EXPECT_NEAR(sum_r / sum_w, red, 1e-6);
    EXPECT_EQ(at(flat, "5.rule.+rgba"), at(flat, "5.file.wide_rgba_plus.ct.value"));
}

// The committed page of docs/interpolation.md: current, under 2 MB, offline, and with every
// pixel of the undersampled frame either sampled or padded from a named neighbour.
TEST(Browser, TheInterpolationPageIsCurrentSmallOfflineAndExplainsEveryPaddedPixel) {
    if (const std::string m = missing_browser(); !m.empty()) FB_MISSING(m);
    const fs::path committed = test::source_dir() / "docs/interpolation-page.html";
    ASSERT_TRUE(fs::exists(committed));
    EXPECT_LT(fs::file_size(committed), 2u * 1000 * 1000);

    // Made again as docs/interpolation.md says, it is the same bytes.
    const test::TempDir dir;
    const fs::path out = dir / "interpolation";
    fs::create_directories(out);
    auto r = test::render(test::source_dir() / "scenes/interpolation.mi", out,
                          "--keep-samples " + test::shell_quote((out / "samples.fbs").string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fs::path page = dir / "interpolation-page.html";
    r = test::run(tool("fbview") + " " + test::shell_quote(out.string()) + " -o " +
                  test::shell_quote(page.string()) + " --command " +
                  test::shell_quote(std::string(kInterpolationCommand)));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(test::read_bytes(page) == test::read_bytes(committed))
        << "docs/interpolation-page.html is out of date: make it again with the commands in "
           "docs/interpolation.md";

    r = test::run("python3 " + test::shell_quote((browser_dir() / "page_data.py").string()) + " " +
                  test::shell_quote(committed.string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fs::path report = dir / "report.txt";
    test::write_text(report, r.out);
    const Flat data = read_flat(report);
    EXPECT_EQ(at(data, "coarse_i.window_pixels"), "19200");
    EXPECT_EQ(at(data, "coarse_i.neither"), "0");
    EXPECT_NE(at(data, "coarse_i.padded"), "0");
    EXPECT_EQ(at(data, "coarse_i.rules_complete"), "true");
    EXPECT_EQ(at(data, "full_i.samples"), "307200");

    // A 4 x 4 lattice cell of the coarse frame and its corners, probed one by one: every
    // pixel shows the rules and either its samples or where its values came from.
    std::string probes = "[";
    std::vector<std::pair<int, int>> pixels;
    for (int y = 56; y <= 60; ++y)
        for (int x = 108; x <= 112; ++x) {
            if (!pixels.empty()) probes += ",";
            probes += probe_json("coarse_i", x, y, "fragment");
            pixels.push_back({x, y});
        }
    probes += "]";
    const fs::path shot = test::binary_dir() / "tests/fbview-interpolation.png";
    const Flat flat = probe(dir, committed, probes,
                            "--screenshot " + test::shell_quote(shot.string()) +
                                " --shot-fragment 'group=full_i&x=110&y=60'");
    ASSERT_FALSE(flat.empty());
    expect_offline(flat, committed);
    for (std::size_t k = 0; k < pixels.size(); ++k) {
        const std::string p = std::to_string(k);
        const auto [x, y] = pixels[k];
        EXPECT_NE(flat.find(p + ".rule.-z"), flat.end()) << x << " " << y;
        EXPECT_NE(flat.find(p + ".rule.+tag"), flat.end()) << x << " " << y;
        const bool sampled = flat.count(p + ".sample.0.index") > 0;
        EXPECT_NE(sampled, !at(flat, p + ".padding.nearest").empty()) << x << " " << y;
        for (const char* file :
             {"coarse_z_minus.zt", "coarse_z_plus.zt", "coarse_tag_plus.tt", "coarse_rgba_plus.ct"})
            expect_file_values(flat, static_cast<int>(k), out / file, x, y);
    }
    EXPECT_TRUE(fs::exists(shot));
}

}  // namespace
}  // namespace fbtrace
