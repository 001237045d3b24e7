// Infinite two-sided planes: tested directly, never put in the BVH (no box bounds them).
#pragma once

#include "tessera/vec3.h"

namespace tessera::detail {

struct PlaneShape {
    Vec3 point;
    Vec3 normal;  // unit length; the front side
};

// Parameter t > 0 where the ray o + t d meets the plane; false when it runs parallel to the
// plane or meets it behind its origin. t = num / denom is positive only when the two have one
// sign, so only then is it divided out (a shadow ray leaving a floor toward a light above
// it, the common case, needs no division).
inline bool plane_hit(const PlaneShape& p, const Vec3& o, const Vec3& d, double& t) {
    const double denom = dot(d, p.normal);
    const double num = dot(p.point - o, p.normal);
    if (!(num > 0 ? denom > 0 : num < 0 && denom < 0)) return false;
    t = num / denom;
    return t > 0;
}

// The point moved onto the plane along its normal. A hit point o + t d carries the rounding
// error of a long ray; snapping leaves only an error of the size of the coordinates, and puts
// points of an axis-aligned plane exactly on it (no checker acne where the plane meets a
// cube face of the pattern).
inline Vec3 snap_to_plane(const Vec3& p, const Vec3& point, const Vec3& normal) {
    return p - dot(p - point, normal) * normal;
}

}  // namespace tessera::detail
