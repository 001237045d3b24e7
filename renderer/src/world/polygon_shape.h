// A polygon as the World holds it: a plane test, then point-in-polygon (core/polygon.h) on the
// projection onto the plane of the two axes the normal is least aligned with.
#pragma once

#include <cstdint>

#include "core/polygon.h"
#include "tessera/vec3.h"

namespace tessera::detail {

struct PolygonShape {
    Vec3 normal;                 // unit; the front, from which the vertices run counter-clockwise
    Vec3 point;                  // a point of the plane
    int axis_u = 0, axis_v = 1;  // the axes kept by the projection
    std::uint32_t first = 0;     // the projected vertices: first..first+count-1 of the world's
    std::uint32_t count = 0;
};

}  // namespace tessera::detail
