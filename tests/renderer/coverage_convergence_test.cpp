// Coverage converges to the exact covered area of a slanted edge at least as fast as
// 1/sqrt(samples per pixel); the table of errors is printed.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "renderer/session.h"
#include "tests/support/test_support.h"

namespace fbtrace::render {
namespace {

constexpr int kSize = 32;

// Area of the unit pixel square at (i, j) below the raster line through p0 and p1
// (Sutherland–Hodgman against one half-plane, then the shoelace formula).
double covered_area(int i, int j, double x0, double y0, double x1, double y1) {
    auto side = [&](double x, double y) { return (x1 - x0) * (y - y0) - (y1 - y0) * (x - x0); };
    const double sq[4][2] = {
        {double(i), double(j)}, {i + 1.0, double(j)}, {i + 1.0, j + 1.0}, {double(i), j + 1.0}};
    std::vector<std::array<double, 2>> out;
    for (int k = 0; k < 4; ++k) {
        const double* a = sq[k];
        const double* b = sq[(k + 1) % 4];
        const double sa = side(a[0], a[1]), sb = side(b[0], b[1]);
        if (sa <= 0) out.push_back({a[0], a[1]});  // below the line (x0 < x1)
        if ((sa < 0) != (sb < 0) && sa != sb) {
            const double t = sa / (sa - sb);
            out.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
        }
    }
    double area = 0;
    for (std::size_t k = 0; k < out.size(); ++k) {
        const auto& a = out[k];
        const auto& b = out[(k + 1) % out.size()];
        area += a[0] * b[1] - b[0] * a[1];
    }
    return std::fabs(area) / 2;
}

TEST(CoverageConvergence, SlantedEdgeErrorFallsAtLeastAsOneOverSqrtSpp) {
    // The edge in raster space; the quad below it is built at depth 2 where raster maps to
    // world linearly: world = ((raster / size) - 0.5) * 2 (aperture 1, focal 1).
    const double x0 = -5, y0 = 3.3, x1 = 40, y1 = 25.7;
    auto world = [](double r) { return std::to_string((r / kSize - 0.5) * 2.0); };
    const std::string quad = world(x0) + " " + world(-20) + " -2  " + world(x1) + " " + world(-20) +
                             " -2  " + world(x1) + " " + world(y1) + " -2  " + world(x0) + " " +
                             world(y0) + " -2";
    std::vector<double> errors;
    std::printf("%6s %14s %18s\n", "spp", "mean |error|", "error * sqrt(spp)");
    for (int level = 0; level <= 4; ++level) {
        const std::string l = std::to_string(level);
        const std::string scene =
            "options \"opt\"\n  samples " + l + " " + l +
            "\n  jitter 1\nend options\n"
            "camera \"cam\"\n  output \"coverage\" \"null\" \"c\"\n  focal 1\n  aperture 1\n"
            "  aspect 1\n  resolution 32 32\nend camera\n"
            "instance \"cam_i\" \"cam\" end instance\n"
            "object \"below\" tag 1\n  group\n    " +
            quad +
            "\n    v 0 v 1 v 2 v 3\n    c 0 1 2 3\n  end group\nend object\n"
            "instance \"below_i\" \"below\" end instance\n"
            "instgroup \"root\" \"cam_i\" \"below_i\" end instgroup\n"
            "render \"root\" \"cam_i\" \"opt\"\n";
        test::TempDir dir;
        test::write_text(dir / "s.mi", scene);
        SessionOptions options;
        options.keep_buffers = true;
        Diagnostics diags;
        SessionReport report;
        ASSERT_EQ(run_session(dir / "s.mi", options, diags, &report), ExitCode::kOk)
            << diags.format();
        const fb::Plane* cov =
            report.frames[0].buffers.find(fb::BufferId::kCoverage, fb::Interp::kLast);
        double sum = 0;
        int edge_pixels = 0;
        for (int j = 0; j < kSize; ++j)
            for (int i = 0; i < kSize; ++i) {
                const double exact = covered_area(i, j, x0, y0, x1, y1);
                if (exact <= 1e-9 || exact >= 1 - 1e-9) continue;  // the edge's pixels only
                sum += std::fabs(cov->values[static_cast<std::size_t>(j * kSize + i)] - exact);
                ++edge_pixels;
            }
        ASSERT_GT(edge_pixels, 30);
        const double error = sum / edge_pixels;
        const int spp = 1 << (2 * level);
        errors.push_back(error);
        std::printf("%6d %14.5f %18.5f\n", spp, error, error * std::sqrt(spp));
    }
    for (std::size_t k = 1; k < errors.size(); ++k) {
        const double spp = std::pow(4.0, static_cast<double>(k));
        EXPECT_LE(errors[k], errors[0] / std::sqrt(spp)) << "at " << spp << " spp";
    }
}

}  // namespace
}  // namespace fbtrace::render
