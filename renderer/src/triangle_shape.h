// The watertight ray-triangle test (Woop, Benthin, Wald, "Watertight Ray/Triangle
// Intersection", JCGT 2013): a ray through a shared edge or vertex hits at least one of the
// triangles that share it, and no float equality decides anything.
#pragma once

#include <algorithm>
#include <cmath>

#include "float_bounds.h"
#include "ray.h"
#include "tessera/vec3.h"

namespace tessera::detail {

struct TriangleShape {
    Vec3 p0, p1, p2;  // counter-clockwise seen from the front
};

struct TriangleHit {
    double t;
    double b0, b1, b2;  // barycentric weights of p0, p1, p2
};

// True, with the hit, when the ray meets the triangle at a t in (0, tmax).
inline bool intersect_triangle(const TriangleShape& tri, const TraversalRay& r, double tmax,
                               TriangleHit& hit) {
    const Vec3 a = tri.p0 - r.origin;
    const Vec3 b = tri.p1 - r.origin;
    const Vec3 c = tri.p2 - r.origin;
    // Shear and scale so that the ray runs along +z from the origin.
    const double ax = a[r.kx] - r.sx * a[r.kz];
    const double ay = a[r.ky] - r.sy * a[r.kz];
    const double bx = b[r.kx] - r.sx * b[r.kz];
    const double by = b[r.ky] - r.sy * b[r.kz];
    const double cx = c[r.kx] - r.sx * c[r.kz];
    const double cy = c[r.ky] - r.sy * c[r.kz];
    // Edge functions; a shared edge gives exactly opposite values in its two triangles,
    // because the same products are subtracted the other way round.
    const double u = cx * by - cy * bx;
    const double v = ax * cy - ay * cx;
    const double w = bx * ay - by * ax;
    if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;
    const double det = u + v + w;
    if (det == 0) return false;  // seen edge-on, or degenerate
    const double az = r.sz * a[r.kz];
    const double bz = r.sz * b[r.kz];
    const double cz = r.sz * c[r.kz];
    const double t_scaled = u * az + v * bz + w * cz;
    // t = t_scaled / det in (0, tmax), decided without dividing.
    if (det < 0 ? (t_scaled >= 0 || t_scaled < tmax * det)
                : (t_scaled <= 0 || t_scaled > tmax * det)) {
        return false;
    }
    const double inv_det = 1.0 / det;
    const double t = t_scaled * inv_det;
    // Reject t smaller than its own rounding error (Pharr, Jakob, Humphreys, pbrt-v4, 6.5.3):
    // a ray leaving this very triangle must not find it again.
    const double max_zt = std::max({std::fabs(az), std::fabs(bz), std::fabs(cz)});
    const double max_xt = std::max({std::fabs(ax), std::fabs(bx), std::fabs(cx)});
    const double max_yt = std::max({std::fabs(ay), std::fabs(by), std::fabs(cy)});
    const double delta_z = gamma(3) * max_zt;
    const double delta_x = gamma(5) * (max_xt + max_zt);
    const double delta_y = gamma(5) * (max_yt + max_zt);
    const double delta_e = 2 * (gamma(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    const double max_e = std::max({std::fabs(u), std::fabs(v), std::fabs(w)});
    const double delta_t =
        3 * (gamma(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * std::fabs(inv_det);
    if (t <= delta_t) return false;
    hit = {t, u * inv_det, v * inv_det, w * inv_det};
    return true;
}

}  // namespace tessera::detail
