// Tests of the polygon triangulator: convex, concave, holes, collinear and duplicate points.
#include "renderer/triangulate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

namespace fbtrace::render {
namespace {

// Signed area of a triangle seen along +z (polygons in these tests lie in z = const planes).
double signed_area_z(const std::vector<glm::vec3>& p, const glm::uvec3& t) {
    const glm::dvec3 a = p[t.x], b = p[t.y], c = p[t.z];
    return 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
}

// Shoelace area of a loop in the z = const plane.
double loop_area(const std::vector<glm::vec3>& p, const std::vector<std::uint32_t>& loop) {
    double a = 0;
    for (std::size_t i = 0; i < loop.size(); ++i) {
        const glm::dvec3 u = p[loop[i]], v = p[loop[(i + 1) % loop.size()]];
        a += 0.5 * (u.x * v.y - v.x * u.y);
    }
    return a;
}

std::vector<std::uint32_t> iota(std::uint32_t first, std::uint32_t count) {
    std::vector<std::uint32_t> v(count);
    std::iota(v.begin(), v.end(), first);
    return v;
}

// Every triangle counter-clockwise (positive area), none degenerate, the areas summing to
// `expected`, and every index one of the polygon's.
void expect_valid(const std::vector<glm::vec3>& p, const std::vector<glm::uvec3>& tris,
                  double expected, std::size_t expected_count) {
    EXPECT_EQ(tris.size(), expected_count);
    double sum = 0;
    for (const glm::uvec3& t : tris) {
        ASSERT_LT(t.x, p.size());
        ASSERT_LT(t.y, p.size());
        ASSERT_LT(t.z, p.size());
        const double a = signed_area_z(p, t);
        EXPECT_GT(a, 0.0) << "triangle " << t.x << " " << t.y << " " << t.z;
        sum += a;
    }
    EXPECT_NEAR(sum, expected, 1e-9 * std::max(1.0, expected));
}

TEST(Triangulate, TriangleStaysAsGiven) {
    std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    auto tris = triangulate_polygon(p, iota(0, 3));
    ASSERT_EQ(tris.size(), 1u);
    EXPECT_EQ(tris[0], glm::uvec3(0, 1, 2));
}

TEST(Triangulate, ConvexQuadAndPentagon) {
    std::vector<glm::vec3> quad = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
    expect_valid(quad, triangulate_polygon(quad, iota(0, 4)), 2.0, 2);
    std::vector<glm::vec3> pent;
    for (int i = 0; i < 5; ++i) {
        const double a = 2 * M_PI * i / 5;
        pent.emplace_back(std::cos(a), std::sin(a), 3.0f);
    }
    expect_valid(pent, triangulate_polygon(pent, iota(0, 5)), loop_area(pent, iota(0, 5)), 3);
}

TEST(Triangulate, ConcaveLShape) {
    std::vector<glm::vec3> l = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
    expect_valid(l, triangulate_polygon(l, iota(0, 6)), 3.0, 4);
}

TEST(Triangulate, ConcaveUShape) {
    std::vector<glm::vec3> u = {{0, 0, 0}, {3, 0, 0}, {3, 3, 0}, {2, 3, 0},
                                {2, 1, 0}, {1, 1, 0}, {1, 3, 0}, {0, 3, 0}};
    expect_valid(u, triangulate_polygon(u, iota(0, 8)), 7.0, 6);
}

TEST(Triangulate, StartingAtTheReflexVertex) {
    // The same U with its list rotated so the first vertex is reflex.
    std::vector<glm::vec3> u = {{2, 1, 0}, {1, 1, 0}, {1, 3, 0}, {0, 3, 0},
                                {0, 0, 0}, {3, 0, 0}, {3, 3, 0}, {2, 3, 0}};
    expect_valid(u, triangulate_polygon(u, iota(0, 8)), 7.0, 6);
}

TEST(Triangulate, SquareWithSquareHole) {
    std::vector<glm::vec3> p = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0},
                                {1, 1, 0}, {3, 1, 0}, {3, 3, 0}, {1, 3, 0}};
    std::vector<std::vector<std::uint32_t>> holes = {iota(4, 4)};
    // n + h + 2 holes - 2 triangles: 4 + 4 + 2 - 2.
    expect_valid(p, triangulate_polygon(p, iota(0, 4), holes), 12.0, 8);
}

TEST(Triangulate, HoleOrientationDoesNotMatter) {
    std::vector<glm::vec3> p = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0},
                                {1, 1, 0}, {1, 3, 0}, {3, 3, 0}, {3, 1, 0}};
    std::vector<std::vector<std::uint32_t>> holes = {iota(4, 4)};
    expect_valid(p, triangulate_polygon(p, iota(0, 4), holes), 12.0, 8);
}

TEST(Triangulate, TwoHolesSideBySide) {
    std::vector<glm::vec3> p = {{0, 0, 0}, {10, 0, 0}, {10, 4, 0}, {0, 4, 0}, {1, 1, 0}, {3, 1, 0},
                                {3, 3, 0}, {1, 3, 0},  {6, 1, 0},  {9, 1, 0}, {9, 2, 0}, {6, 2, 0}};
    std::vector<std::vector<std::uint32_t>> holes = {iota(4, 4), iota(8, 4)};
    expect_valid(p, triangulate_polygon(p, iota(0, 4), holes), 40.0 - 4.0 - 3.0, 4 + 8 + 4 - 2);
}

TEST(Triangulate, HoleInConcavePolygonBehindAReflexVertex) {
    // A U whose right arm holds a hole: the ray from the hole's rightmost vertex meets the
    // outer edge x = 3.
    std::vector<glm::vec3> p = {{0, 0, 0},       {3, 0, 0},       {3, 3, 0},       {2, 3, 0},
                                {2, 1, 0},       {1, 1, 0},       {1, 3, 0},       {0, 3, 0},
                                {2.2f, 0.2f, 0}, {2.8f, 0.2f, 0}, {2.8f, 2.0f, 0}, {2.2f, 2.0f, 0}};
    std::vector<std::vector<std::uint32_t>> holes = {iota(8, 4)};
    expect_valid(p, triangulate_polygon(p, iota(0, 8), holes), 7.0 - loop_area(p, iota(8, 4)),
                 8 + 4 + 2 - 2);
}

TEST(Triangulate, CollinearPointsMakeNoDegenerateTriangles) {
    // A square with extra points along two edges.
    std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0},
                                {3, 3, 0}, {0, 3, 0}, {0, 2, 0}, {0, 1, 0}};
    auto tris = triangulate_polygon(p, iota(0, 8));
    expect_valid(p, tris, 9.0, 6);
}

TEST(Triangulate, DuplicateVerticesAreIgnored) {
    std::vector<glm::vec3> p = {{0, 0, 0}, {0, 0, 0}, {2, 0, 0}, {2, 1, 0},
                                {1, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
    auto tris = triangulate_polygon(p, iota(0, 8));
    expect_valid(p, tris, 3.0, 4);
}

TEST(Triangulate, DegeneratePolygonGivesNothing) {
    std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
    EXPECT_TRUE(triangulate_polygon(p, iota(0, 4)).empty());
    std::vector<glm::vec3> two = {{0, 0, 0}, {1, 0, 0}};
    EXPECT_TRUE(triangulate_polygon(two, iota(0, 2)).empty());
}

TEST(Triangulate, OrientationFollowsTheOuterLoopInAnyPlane) {
    // An L in the plane x = 1, listed clockwise seen from +x: triangles must face -x.
    std::vector<glm::vec3> p = {{1, 0, 0}, {1, 0, 2}, {1, 1, 2}, {1, 1, 1}, {1, 2, 1}, {1, 2, 0}};
    const glm::dvec3 n = newell_normal(p, iota(0, 6));
    EXPECT_LT(n.x, 0.0);
    auto tris = triangulate_polygon(p, iota(0, 6));
    ASSERT_EQ(tris.size(), 4u);
    double area = 0;
    for (const glm::uvec3& t : tris) {
        const glm::dvec3 a = p[t.x], b = p[t.y], c = p[t.z];
        const glm::dvec3 tn = glm::cross(b - a, c - a);
        EXPECT_LT(tn.x, 0.0);
        area += 0.5 * glm::length(tn);
    }
    EXPECT_NEAR(area, 3.0, 1e-9);
}

TEST(Triangulate, TiltedPlaneKeepsArea) {
    // A concave star in a tilted plane: area is preserved in 3D.
    std::vector<glm::vec3> p;
    const glm::dvec3 ex = glm::normalize(glm::dvec3(1, 1, 0));
    const glm::dvec3 ey = glm::normalize(glm::dvec3(-1, 1, 2));
    double area = 0;
    std::vector<glm::dvec2> flat;
    for (int i = 0; i < 10; ++i) {
        const double r = i % 2 ? 0.4 : 1.0;
        const double a = 2 * M_PI * i / 10;
        flat.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    for (std::size_t i = 0; i < flat.size(); ++i) {
        const glm::dvec2 a = flat[i], b = flat[(i + 1) % flat.size()];
        area += 0.5 * (a.x * b.y - b.x * a.y);
        p.emplace_back(ex * a.x + ey * a.y + glm::dvec3(5, -2, 1));
    }
    auto tris = triangulate_polygon(p, iota(0, 10));
    ASSERT_EQ(tris.size(), 8u);
    const glm::dvec3 front = glm::cross(ex, ey);
    double sum = 0;
    for (const glm::uvec3& t : tris) {
        const glm::dvec3 a = p[t.x], b = p[t.y], c = p[t.z];
        const glm::dvec3 tn = glm::cross(b - a, c - a);
        EXPECT_GT(glm::dot(tn, front), 0.0);
        sum += 0.5 * glm::length(tn);
    }
    EXPECT_NEAR(sum, area, 1e-5);
}

TEST(Triangulate, ManyVertexConcaveComb) {
    // A comb with 20 teeth: 2 + 4 * 20 vertices, all of them used.
    std::vector<glm::vec3> p = {{0, 0, 0}, {40, 0, 0}};
    for (int i = 19; i >= 0; --i) {
        p.emplace_back(2 * i + 2, 3, 0);
        p.emplace_back(2 * i + 1, 3, 0);
        p.emplace_back(2 * i + 1, 1, 0);
        p.emplace_back(2 * i, 1, 0);
    }
    const auto n = static_cast<std::uint32_t>(p.size());
    const double area = 40.0 + 20 * 2.0;
    expect_valid(p, triangulate_polygon(p, iota(0, n)), area, n - 2);
}

TEST(Triangulate, RandomStarPolygonsWithHoles) {
    // Star-shaped polygons (radii 0.5..1 at increasing angles) are simple and mostly
    // concave; two holes of radius 0.1 near the centre always fit inside.
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> radius(0.5, 1.0);
    for (int round = 0; round < 200; ++round) {
        const int n = 3 + round % 40;
        std::vector<glm::vec3> p;
        for (int i = 0; i < n; ++i) {
            const double a = 2 * M_PI * i / n, r = radius(rng);
            p.emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
        }
        const int holes_n = round % 3;
        std::vector<std::vector<std::uint32_t>> holes;
        for (int h = 0; h < holes_n; ++h) {
            const auto first = static_cast<std::uint32_t>(p.size());
            const int k = 3 + (round + h) % 6;
            for (int i = 0; i < k; ++i) {
                const double a = 2 * M_PI * i / k;
                p.emplace_back(0.2 * (2 * h - 1) + 0.1 * std::cos(a), 0.1 * std::sin(a), 0.0);
            }
            holes.push_back(iota(first, static_cast<std::uint32_t>(k)));
        }
        double area = loop_area(p, iota(0, static_cast<std::uint32_t>(n)));
        std::size_t expected = static_cast<std::size_t>(n) - 2;
        for (const auto& h : holes) {
            area -= loop_area(p, h);
            expected += h.size() + 2;
        }
        SCOPED_TRACE("round " + std::to_string(round));
        expect_valid(p, triangulate_polygon(p, iota(0, static_cast<std::uint32_t>(n)), holes), area,
                     expected);
    }
}

}  // namespace
}  // namespace fbtrace::render
