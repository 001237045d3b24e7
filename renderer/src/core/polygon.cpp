#include "core/polygon.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace tessera::detail {
namespace {

double orient(const Point2D& a, const Point2D& b, const Point2D& c) {
    return (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
}

bool on_segment(const Point2D& a, const Point2D& b, const Point2D& p) {
    return std::min(a.u, b.u) <= p.u && p.u <= std::max(a.u, b.u) && std::min(a.v, b.v) <= p.v &&
           p.v <= std::max(a.v, b.v);
}

// Whether segments ab and cd share a point (touching counts).
bool segments_meet(const Point2D& a, const Point2D& b, const Point2D& c, const Point2D& d) {
    const double o1 = orient(a, b, c), o2 = orient(a, b, d);
    const double o3 = orient(c, d, a), o4 = orient(c, d, b);
    if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
        return true;
    return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
           (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

std::string format(const char* fmt, double a, double b) {
    char buf[160];
    std::snprintf(buf, sizeof buf, fmt, a, b);
    return buf;
}

// First pair of edges that meet although they should not: non-adjacent edges that touch, or
// adjacent ones that fold back over each other. Edges are swept in order of their smallest u,
// so only pairs whose u-ranges overlap are tested.
std::optional<std::pair<int, int>> crossing_edges(const std::vector<Point2D>& p) {
    const int n = static_cast<int>(p.size());
    auto lo_u = [&](int e) { return std::min(p[e].u, p[(e + 1) % n].u); };
    auto hi_u = [&](int e) { return std::max(p[e].u, p[(e + 1) % n].u); };
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return lo_u(a) < lo_u(b) || (lo_u(a) == lo_u(b) && a < b); });
    for (int oi = 0; oi < n; ++oi) {
        const int e = order[oi];
        for (int oj = oi + 1; oj < n && lo_u(order[oj]) <= hi_u(e); ++oj) {
            const int f = order[oj];
            const int i = std::min(e, f), j = std::max(e, f);
            const Point2D &a = p[i], &b = p[(i + 1) % n], &c = p[j], &d = p[(j + 1) % n];
            const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if (adjacent) {
                // They share one vertex; they overlap only if collinear and turning back.
                const Point2D& shared = (j == i + 1) ? b : a;
                const Point2D& x = (j == i + 1) ? a : b;
                const Point2D& y = (j == i + 1) ? d : c;
                const double ux = x.u - shared.u, vx = x.v - shared.v;
                const double uy = y.u - shared.u, vy = y.v - shared.v;
                if (ux * vy - vx * uy == 0 && ux * uy + vx * vy > 0) return std::pair{i, j};
            } else if (segments_meet(a, b, c, d)) {
                return std::pair{i, j};
            }
        }
    }
    return std::nullopt;
}

}  // namespace

Vec3 newell_normal(const std::vector<Vec3>& v) {
    Vec3 n;
    const std::size_t count = v.size();
    for (std::size_t i = 0; i < count; ++i) {
        const Vec3& a = v[i];
        const Vec3& b = v[(i + 1) % count];
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    return n;
}

void projection_axes(const Vec3& normal, int& axis_u, int& axis_v) {
    const int drop = max_dimension(normal);
    axis_u = drop == 0 ? 1 : 0;
    axis_v = drop == 2 ? 1 : 2;
}

bool point_in_polygon(const Point2D* p, std::uint32_t count, double u, double v) {
    bool inside = false;
    const Point2D* a = &p[count - 1];
    for (std::uint32_t i = 0; i < count; ++i) {
        const Point2D* b = &p[i];
        const bool a_above = a->v >= v;
        const bool b_above = b->v >= v;
        if (a_above != b_above) {
            // Sign of the crossing's u minus `u`, times the sign of the edge's v-extent.
            const double side = (b->u - a->u) * (v - a->v) - (u - a->u) * (b->v - a->v);
            if ((side > 0) == b_above) inside = !inside;
        }
        a = b;
    }
    return inside;
}

std::optional<PolygonProblem> polygon_problem(const std::vector<Vec3>& vertices) {
    const int n = static_cast<int>(vertices.size());
    if (n < 3) return PolygonProblem{-1, "must have at least 3 vertices"};
    for (int i = 0; i < n; ++i) {
        if (vertices[i] == vertices[(i + 1) % n]) {
            if (i == n - 1) {
                return PolygonProblem{i,
                                      "repeats vertex 0; a polygon closes itself, so leave the "
                                      "closing vertex out"};
            }
            return PolygonProblem{i + 1, "repeats the vertex before it"};
        }
    }
    Vec3 lo = vertices[0], hi = vertices[0], centroid;
    for (const Vec3& p : vertices) {
        lo = min(lo, p);
        hi = max(hi, p);
        centroid += p;
    }
    centroid = centroid / n;
    const double size = length(hi - lo);
    const Vec3 area2 = newell_normal(vertices);
    const double area = length(area2) / 2;
    if (!(area > 1e-12 * size * size)) {
        return PolygonProblem{-1, "encloses no area: its vertices all lie on one line"};
    }
    const Vec3 normal = area2 / (2 * area);
    for (int i = 0; i < n; ++i) {
        const double off = std::fabs(dot(vertices[i] - centroid, normal));
        if (off > 1e-6 * size) {
            return PolygonProblem{
                i, format("is %.6g off the plane of the polygon; vertices must be coplanar "
                          "within 1e-6 of its size (%.6g)",
                          off, size)};
        }
    }
    int axis_u, axis_v;
    projection_axes(normal, axis_u, axis_v);
    std::vector<Point2D> flat(n);
    for (int i = 0; i < n; ++i)
        flat[i] = {vertices[i][axis_u], vertices[i][axis_v]};
    if (auto pair = crossing_edges(flat)) {
        return PolygonProblem{-1, "edges " + std::to_string(pair->first) + " and " +
                                      std::to_string(pair->second) +
                                      " meet; a polygon must be simple (edges meet only at "
                                      "their shared vertices)"};
    }
    return std::nullopt;
}

}  // namespace tessera::detail
