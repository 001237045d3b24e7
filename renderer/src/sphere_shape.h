// Ray-sphere intersection that keeps its digits for a small sphere far away.
#pragma once

#include <cmath>
#include <utility>

#include "ray.h"
#include "tessera/vec3.h"

namespace tessera::detail {

struct SphereShape {
    Vec3 center;
    double radius = 1;
};

// Both parameters t0 <= t1 where the line o + t d meets the sphere; false if it misses.
//
// The textbook discriminant b^2 - 4ac subtracts two nearly equal numbers of the size of the
// squared distance and loses every digit once the sphere is small against its distance. This
// is the cancellation-free form (Haines, Guenther, Akenine-Moller, "Precision Improvements for
// Ray/Sphere Intersection", Ray Tracing Gems, 2019): the discriminant from the perpendicular
// distance of the centre to the line, and the root that needs no subtraction first, the other
// one from Vieta's formula.
inline bool sphere_roots(const SphereShape& s, const Vec3& o, const Vec3& d, double& t0,
                         double& t1) {
    const Vec3 f = o - s.center;
    const double a = dot(d, d);
    const double b = dot(f, d);      // half the textbook b
    const Vec3 l = f - (b / a) * d;  // centre to the closest point of the line
    const double r2 = s.radius * s.radius;
    const double disc = r2 - dot(l, l);
    if (disc < 0) return false;
    const double c = dot(f, f) - r2;
    const double q = -(b + std::copysign(std::sqrt(a * disc), b));
    if (q == 0) {  // o at the centre of a zero-size sphere: nothing to hit
        return false;
    }
    t0 = c / q;
    t1 = q / a;
    if (t0 > t1) std::swap(t0, t1);
    return true;
}

}  // namespace tessera::detail
