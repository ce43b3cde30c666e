// Triangulation of planar 3D polygons with holes: hole bridging, then ear clipping.
#include "renderer/triangulate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace fbtrace::render {
namespace {

struct Vec2 {
    double x, y;
};

double cross(const Vec2& a, const Vec2& b, const Vec2& c) {
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

bool same(const Vec2& a, const Vec2& b) {
    return a.x == b.x && a.y == b.y;
}

double distance(const Vec2& a, const Vec2& b) {
    return std::hypot(b.x - a.x, b.y - a.y);
}

// |sin| of a turn below which three points count as collinear.
constexpr double kFlatSine = 1e-10;

enum class Turn { kConvex, kReflex, kFlat, kSpike };

struct Node {
    std::uint32_t point;
    Vec2 p;
    std::uint32_t prev, next;
};

// The polygon as circular doubly linked lists of nodes; holes are spliced into the outer loop.
class Rings {
  public:
    explicit Rings(double tolerance) : tolerance_(tolerance) {}

    // Appends a closed loop and returns its first node.
    std::uint32_t add_loop(const std::vector<std::uint32_t>& points, const std::vector<Vec2>& pos) {
        const auto first = static_cast<std::uint32_t>(nodes_.size());
        const auto n = static_cast<std::uint32_t>(points.size());
        for (std::uint32_t i = 0; i < n; ++i)
            nodes_.push_back({points[i], pos[i], first + (i + n - 1) % n, first + (i + 1) % n});
        return first;
    }

    // Joins the hole starting at `hole` to the loop containing `outer` by a pair of edges
    // (Eberly, "Triangulation by Ear Clipping": the rightmost hole vertex and a visible one).
    bool bridge(std::uint32_t hole, std::uint32_t outer) {
        std::uint32_t m = hole;
        for (std::uint32_t q = nodes_[hole].next; q != hole; q = nodes_[q].next)
            if (nodes_[q].p.x > nodes_[m].p.x) m = q;
        const Vec2 mp = nodes_[m].p;

        double best_x = std::numeric_limits<double>::infinity();
        std::uint32_t edge = 0;
        bool hit = false;
        std::uint32_t q = outer;
        do {
            const Vec2 a = nodes_[q].p;
            const Vec2 b = nodes_[nodes_[q].next].p;
            if (a.y != b.y && std::min(a.y, b.y) <= mp.y && mp.y <= std::max(a.y, b.y)) {
                const double x = a.x + (mp.y - a.y) * (b.x - a.x) / (b.y - a.y);
                if (x >= mp.x && x < best_x) {
                    best_x = x;
                    edge = q;
                    hit = true;
                }
            }
            q = nodes_[q].next;
        } while (q != outer);
        if (!hit) return false;

        const Vec2 ip{best_x, mp.y};
        const std::uint32_t e0 = edge, e1 = nodes_[edge].next;
        std::uint32_t p = nodes_[e0].p.x >= nodes_[e1].p.x ? e0 : e1;
        if (same(nodes_[e0].p, ip)) p = e0;
        if (same(nodes_[e1].p, ip)) p = e1;

        // A reflex vertex inside triangle (M, I, P) hides P; the one closest in angle to the
        // ray is visible instead.
        if (!same(nodes_[p].p, ip)) {
            const Vec2 pp = nodes_[p].p;
            const bool ccw = cross(mp, ip, pp) > 0;
            double best_angle = std::numeric_limits<double>::infinity();
            double best_dist = best_angle;
            std::uint32_t chosen = p;
            q = outer;
            do {
                const Vec2 r = nodes_[q].p;
                if (!same(r, pp) && turn(q) != Turn::kConvex &&
                    (ccw ? inside(mp, ip, pp, r) : inside(mp, pp, ip, r))) {
                    const double angle = std::abs(std::atan2(r.y - mp.y, r.x - mp.x));
                    const double dist = distance(mp, r);
                    if (angle < best_angle || (angle == best_angle && dist < best_dist)) {
                        best_angle = angle;
                        best_dist = dist;
                        chosen = q;
                    }
                }
                q = nodes_[q].next;
            } while (q != outer);
            p = chosen;
        }

        // Earlier bridges duplicate vertices: connect the copy whose corner opens towards M.
        q = outer;
        do {
            if (same(nodes_[q].p, nodes_[p].p) && in_corner(q, mp)) {
                p = q;
                break;
            }
            q = nodes_[q].next;
        } while (q != outer);

        const auto m2 = static_cast<std::uint32_t>(nodes_.size());
        const std::uint32_t p2 = m2 + 1;
        const std::uint32_t m_prev = nodes_[m].prev, p_next = nodes_[p].next;
        nodes_.push_back({nodes_[m].point, nodes_[m].p, m_prev, p2});
        nodes_.push_back({nodes_[p].point, nodes_[p].p, m2, p_next});
        nodes_[m_prev].next = m2;
        nodes_[p_next].prev = p2;
        nodes_[p].next = m;
        nodes_[m].prev = p;
        return true;
    }

    // Clips ears off the loop through `start` (`count` nodes), appending triangles to `out`.
    void clip(std::uint32_t start, std::size_t count, std::vector<glm::uvec3>& out) {
        std::uint32_t cur = start;
        std::size_t stalled = 0;
        while (count > 3) {
            const std::uint32_t a = nodes_[cur].prev, c = nodes_[cur].next;
            const Turn t = turn(cur);
            if (t == Turn::kSpike || same(nodes_[a].p, nodes_[c].p)) {
                unlink(cur);
                --count;
                cur = a;
                stalled = 0;
            } else if (t == Turn::kConvex && is_ear(cur)) {
                emit(cur, out);
                unlink(cur);
                --count;
                cur = c;
                stalled = 0;
            } else if (++stalled > count) {
                // No ear in a whole round: the loop is not simple (numerically or really).
                if (!clip_anyway(cur, out)) return;
                --count;
                stalled = 0;
            } else {
                cur = c;
            }
        }
        if (count == 3 && turn(cur) == Turn::kConvex) emit(cur, out);
    }

  private:
    Turn turn(std::uint32_t b) const {
        const Vec2 pa = nodes_[nodes_[b].prev].p, pb = nodes_[b].p, pc = nodes_[nodes_[b].next].p;
        const double cr = cross(pa, pb, pc);
        if (std::abs(cr) <= kFlatSine * distance(pa, pb) * distance(pb, pc)) {
            const double dot = (pa.x - pb.x) * (pc.x - pb.x) + (pa.y - pb.y) * (pc.y - pb.y);
            return dot > 0 ? Turn::kSpike : Turn::kFlat;
        }
        return cr > 0 ? Turn::kConvex : Turn::kReflex;
    }

    // Inside or on the boundary of the counter-clockwise triangle abc.
    bool inside(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& p) const {
        return cross(a, b, p) >= -tolerance_ && cross(b, c, p) >= -tolerance_ &&
               cross(c, a, p) >= -tolerance_;
    }

    // True if `m` lies in the interior angle at node q.
    bool in_corner(std::uint32_t q, const Vec2& m) const {
        const Vec2 a = nodes_[nodes_[q].prev].p, b = nodes_[q].p, c = nodes_[nodes_[q].next].p;
        if (cross(a, b, c) >= 0) return cross(a, b, m) >= 0 && cross(b, c, m) >= 0;
        return cross(a, b, m) >= 0 || cross(b, c, m) >= 0;
    }

    // Only non-convex vertices can lie inside a convex ear of a simple polygon.
    bool is_ear(std::uint32_t b) const {
        const std::uint32_t a = nodes_[b].prev, c = nodes_[b].next;
        const Vec2 pa = nodes_[a].p, pb = nodes_[b].p, pc = nodes_[c].p;
        for (std::uint32_t q = nodes_[c].next; q != a; q = nodes_[q].next) {
            const Vec2 r = nodes_[q].p;
            if (same(r, pa) || same(r, pb) || same(r, pc)) continue;
            if (turn(q) != Turn::kConvex && inside(pa, pb, pc, r)) return false;
        }
        return true;
    }

    // Fallback: drop a flat vertex (no area is lost), else clip the widest convex corner.
    bool clip_anyway(std::uint32_t& cur, std::vector<glm::uvec3>& out) {
        std::uint32_t widest = cur;
        double widest_cross = 0;
        std::uint32_t q = cur;
        do {
            const Turn t = turn(q);
            if (t == Turn::kFlat) {
                cur = nodes_[q].next;
                unlink(q);
                return true;
            }
            const double cr =
                cross(nodes_[nodes_[q].prev].p, nodes_[q].p, nodes_[nodes_[q].next].p);
            if (t == Turn::kConvex && cr > widest_cross) {
                widest_cross = cr;
                widest = q;
            }
            q = nodes_[q].next;
        } while (q != cur);
        if (widest_cross <= 0) return false;
        emit(widest, out);
        cur = nodes_[widest].next;
        unlink(widest);
        return true;
    }

    void emit(std::uint32_t b, std::vector<glm::uvec3>& out) const {
        out.emplace_back(nodes_[nodes_[b].prev].point, nodes_[b].point,
                         nodes_[nodes_[b].next].point);
    }

    void unlink(std::uint32_t b) {
        nodes_[nodes_[b].prev].next = nodes_[b].next;
        nodes_[nodes_[b].next].prev = nodes_[b].prev;
    }

    std::vector<Node> nodes_;
    double tolerance_;
};

// Signed area (counter-clockwise positive) of a projected loop.
double signed_area(const std::vector<Vec2>& loop) {
    double a = 0;
    for (std::size_t i = 0, n = loop.size(); i < n; ++i) {
        const Vec2& p = loop[i];
        const Vec2& q = loop[(i + 1) % n];
        a += p.x * q.y - q.x * p.y;
    }
    return 0.5 * a;
}

}  // namespace

glm::dvec3 newell_normal(std::span<const glm::vec3> points, std::span<const std::uint32_t> loop) {
    glm::dvec3 n(0.0);
    for (std::size_t i = 0, count = loop.size(); i < count; ++i) {
        const glm::dvec3 p = points[loop[i]];
        const glm::dvec3 q = points[loop[(i + 1) % count]];
        n.x += (p.y - q.y) * (p.z + q.z);
        n.y += (p.z - q.z) * (p.x + q.x);
        n.z += (p.x - q.x) * (p.y + q.y);
    }
    return n;
}

namespace {

// The plane a polygon is projected to: the two kept axes (the dominant axis of the normal
// dropped), ordered so that the outer loop turns counter-clockwise, and the size of the
// polygon that scales the zero-area tolerance.
struct Projection {
    int u_axis = 0;
    int v_axis = 1;
    double tolerance = 0;
};

// The outer loop's projection; nullopt when the loop has no area.
std::optional<Projection> projection_of(std::span<const glm::vec3> points,
                                        std::span<const std::uint32_t> outer) {
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
    for (std::uint32_t i : outer) {
        lo = glm::min(lo, glm::dvec3(points[i]));
        hi = glm::max(hi, glm::dvec3(points[i]));
    }
    const double extent = glm::length(hi - lo);
    const glm::dvec3 normal = newell_normal(points, outer);
    if (!(glm::length(normal) > 1e-12 * extent * extent)) return std::nullopt;
    // Swapping the kept axes keeps the triangles' orientation as the loop's.
    const glm::dvec3 size = glm::abs(normal);
    const int axis = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
    Projection plane;
    plane.u_axis = (axis + 1) % 3;
    plane.v_axis = (axis + 2) % 3;
    if (normal[axis] < 0) std::swap(plane.u_axis, plane.v_axis);
    plane.tolerance = 1e-12 * extent * extent;
    return plane;
}

// A loop projected, without consecutive repeated points: its point indices and positions.
struct ProjectedLoop {
    std::vector<std::uint32_t> ids;
    std::vector<Vec2> pos;
    double max_x = 0;  // holes: the rightmost x, which orders their bridging
};

ProjectedLoop project_loop(std::span<const glm::vec3> points, const Projection& plane,
                           std::span<const std::uint32_t> loop) {
    ProjectedLoop out;
    for (std::uint32_t i : loop) {
        const Vec2 p{points[i][plane.u_axis], points[i][plane.v_axis]};
        if (!out.pos.empty() && same(out.pos.back(), p)) continue;
        out.ids.push_back(i);
        out.pos.push_back(p);
    }
    while (out.pos.size() > 1 && same(out.pos.front(), out.pos.back())) {
        out.ids.pop_back();
        out.pos.pop_back();
    }
    return out;
}

// True when every turn of the loop is clearly convex (a fan triangulates it).
bool strictly_convex(const std::vector<Vec2>& loop) {
    for (std::size_t i = 0, n = loop.size(); i < n; ++i) {
        const Vec2& a = loop[(i + n - 1) % n];
        const Vec2& b = loop[i];
        const Vec2& c = loop[(i + 1) % n];
        if (cross(a, b, c) <= kFlatSine * distance(a, b) * distance(b, c)) return false;
    }
    return true;
}

// The holes with area, projected, turning clockwise, rightmost first (the bridging order).
std::vector<ProjectedLoop> hole_loops(std::span<const glm::vec3> points, const Projection& plane,
                                      std::span<const std::vector<std::uint32_t>> holes) {
    std::vector<ProjectedLoop> loops;
    for (const std::vector<std::uint32_t>& h : holes) {
        ProjectedLoop hole = project_loop(points, plane, h);
        const double area = hole.pos.size() >= 3 ? signed_area(hole.pos) : 0.0;
        if (!(std::abs(area) > plane.tolerance)) continue;
        if (area > 0) {  // holes run clockwise
            std::reverse(hole.ids.begin(), hole.ids.end());
            std::reverse(hole.pos.begin(), hole.pos.end());
        }
        hole.max_x = -std::numeric_limits<double>::infinity();
        for (const Vec2& p : hole.pos)
            hole.max_x = std::max(hole.max_x, p.x);
        loops.push_back(std::move(hole));
    }
    std::sort(loops.begin(), loops.end(),
              [](const ProjectedLoop& a, const ProjectedLoop& b) { return a.max_x > b.max_x; });
    return loops;
}

}  // namespace

std::vector<glm::uvec3> triangulate_polygon(std::span<const glm::vec3> points,
                                            std::span<const std::uint32_t> outer,
                                            std::span<const std::vector<std::uint32_t>> holes) {
    std::vector<glm::uvec3> out;
    if (outer.size() < 3) return out;
    const std::optional<Projection> plane = projection_of(points, outer);
    if (!plane) return out;
    const ProjectedLoop outer_loop = project_loop(points, *plane, outer);
    if (outer_loop.pos.size() < 3) return out;
    if (holes.empty() && strictly_convex(outer_loop.pos)) {
        for (std::size_t i = 1; i + 1 < outer_loop.ids.size(); ++i)
            out.emplace_back(outer_loop.ids[0], outer_loop.ids[i], outer_loop.ids[i + 1]);
        return out;
    }
    Rings rings(plane->tolerance);
    const std::uint32_t start = rings.add_loop(outer_loop.ids, outer_loop.pos);
    std::size_t count = outer_loop.ids.size();
    for (const ProjectedLoop& hole : hole_loops(points, *plane, holes)) {
        const std::uint32_t first = rings.add_loop(hole.ids, hole.pos);
        if (rings.bridge(first, start)) count += hole.ids.size() + 2;
    }
    rings.clip(start, count, out);
    return out;
}

}  // namespace fbtrace::render
