// Ray-sphere intersection that keeps its digits for a small sphere far away.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/ray.h"
#include "tessera/vec3.h"

namespace tessera::detail {

struct SphereShape {
    Vec3 center;
    double radius = 1;
};

// Both parameters t0 <= t1 where the line o + t d meets the sphere of centre o - f and radius
// `radius`; false if it misses.
// The cancellation-free form (Haines, Guenther, Akenine-Moller, Ray Tracing Gems, 2019; see
// docs/architecture.md, "Correct where the textbook methods fail"): the discriminant from the
// centre's distance to the line, the root that needs no subtraction, the other by Vieta.
inline bool sphere_roots_from(const Vec3& f, double radius, const Vec3& d, double& t0, double& t1) {
    const double a = dot(d, d);
    const double b = dot(f, d);      // half the textbook b
    const Vec3 l = f - (b / a) * d;  // centre to the closest point of the line
    const double r2 = radius * radius;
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

// Both parameters t0 <= t1 where the line o + t d meets the sphere; false if it misses. Squares of
// lengths above 2^500 would overflow, and below 2^-500 lose their digits (or all of them) to
// underflow: a sphere that large or small, or an origin that far from the centre, is solved in
// units of a power of two near their size, which scales every value exactly, and t is scaled back.
// Without this a sphere of radius 1e155 is never hit, and one of radius 1e-200 is hit by every ray
// near it.
[[gnu::cold, gnu::noinline]] inline bool sphere_roots_scaled(const SphereShape& s, const Vec3& o,
                                                             const Vec3& d, double& t0,
                                                             double& t1) {
    const double size = std::max({max_component(abs(o)), max_component(abs(s.center)), s.radius});
    int exponent;
    std::frexp(size, &exponent);  // size < 2^exponent
    const double unit = std::ldexp(1.0, -exponent);
    if (!sphere_roots_from(o * unit - s.center * unit, s.radius * unit, d, t0, t1)) return false;
    t0 /= unit;
    t1 /= unit;
    return true;
}

inline bool sphere_roots(const SphereShape& s, const Vec3& o, const Vec3& d, double& t0,
                         double& t1) {
    const Vec3 f = o - s.center;
    if (s.radius < 0x1p500 && s.radius > 0x1p-500 && max_component(abs(f)) < 0x1p500) {
        return sphere_roots_from(f, s.radius, d, t0, t1);
    }
    return sphere_roots_scaled(s, o, d, t0, t1);
}

}  // namespace tessera::detail
