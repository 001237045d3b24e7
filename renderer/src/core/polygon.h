// The geometry of planar polygons, convex or concave, that every stage uses: the checks of
// validation, the plane and projection the World keeps, the point-in-polygon test of tracing.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tessera/vec3.h"

namespace tessera::detail {

struct Point2D {
    double u, v;
};

// Newell's normal: twice the vector area of the polygon. Pointing to the front, and correct
// for concave and slightly non-planar polygons, where a cross product of two edges is not.
Vec3 newell_normal(const std::vector<Vec3>& vertices);

// Axes kept when projecting along `normal` onto its dominant coordinate plane.
void projection_axes(const Vec3& normal, int& axis_u, int& axis_v);

// Crossing-number test (Haines, "Point in Polygon Strategies", Graphics Gems IV): counts the
// edges that cross the ray from (u, v) toward +u. An edge counts when one end lies on or above
// the line and the other below, so a vertex on the line is counted once, never twice, and no
// division or exact equality is needed.
bool point_in_polygon(const Point2D* vertices, std::uint32_t count, double u, double v);

// What makes a polygon unusable, if anything: fewer than three vertices, a repeated vertex,
// no area, vertices off its plane by more than 1e-6 of its size, or crossing edges.
struct PolygonProblem {
    int vertex = -1;  // the vertex to point at, or -1 for the polygon as a whole
    std::string message;
};
std::optional<PolygonProblem> polygon_problem(const std::vector<Vec3>& vertices);

}  // namespace tessera::detail
