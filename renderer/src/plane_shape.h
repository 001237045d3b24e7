// Infinite two-sided planes: tested directly, never put in the BVH (no box bounds them).
#pragma once

#include "tessera/vec3.h"

namespace tessera::detail {

struct PlaneShape {
    Vec3 point;
    Vec3 normal;  // unit length; the front side
};

// Parameter where the line o + t d meets the plane; false when the ray runs parallel to it.
inline bool plane_hit(const PlaneShape& p, const Vec3& o, const Vec3& d, double& t) {
    const double denom = dot(d, p.normal);
    if (denom == 0) return false;
    t = dot(p.point - o, p.normal) / denom;
    return true;
}

// The point moved onto the plane along its normal. A hit point o + t d carries the rounding
// error of a long ray; snapping leaves only an error of the size of the coordinates, and puts
// points of an axis-aligned plane exactly on it (no checker acne where the plane meets a
// cube face of the pattern).
inline Vec3 snap_to_plane(const Vec3& p, const Vec3& point, const Vec3& normal) {
    return p - dot(p - point, normal) * normal;
}

}  // namespace tessera::detail
