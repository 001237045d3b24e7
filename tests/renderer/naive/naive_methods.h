// The textbook methods Tessera does not use, kept as test-only references: the stability
// tests and bench/stability measure each one failing beside Tessera's method holding. Each is
// written as the tutorials write it, in its most favourable form (no epsilon that would reject
// small triangles outright, no shortcut that would make it fail more), so that what fails is
// the method, not a constant chosen to make it fail. Never used by the renderer.
#pragma once

#include <cmath>

#include "tessera/vec3.h"
#include "trace/surface.h"

namespace tessera::naive {

// The textbook quadratic: a t^2 + b t + c = 0 with a = d.d, b = 2 (o - centre).d and
// c = |o - centre|^2 - r^2, discriminant b^2 - 4ac, roots (-b -+ sqrt(disc)) / 2a. Far from a
// small sphere b^2 and 4ac agree in every digit they have, and their difference is noise.
inline bool sphere_roots(const Vec3& center, double radius, const Vec3& o, const Vec3& d,
                         double& t0, double& t1) {
    const Vec3 f = o - center;
    const double a = dot(d, d);
    const double b = 2 * dot(f, d);
    const double c = dot(f, f) - radius * radius;
    const double disc = b * b - 4 * a * c;
    if (disc < 0) return false;
    const double root = std::sqrt(disc);
    t0 = (-b - root) / (2 * a);
    t1 = (-b + root) / (2 * a);
    return true;
}

// A three-vector in the precision T, for the Moller-Trumbore test in float and in double.
template <class T>
struct V3 {
    T x, y, z;
};
template <class T>
V3<T> to_v3(const Vec3& v) {
    return {static_cast<T>(v.x), static_cast<T>(v.y), static_cast<T>(v.z)};
}
template <class T>
V3<T> operator-(const V3<T>& a, const V3<T>& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
T dot(const V3<T>& a, const V3<T>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
V3<T> cross(const V3<T>& a, const V3<T>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Moller and Trumbore, "Fast, Minimum Storage Ray/Triangle Intersection" (1997), two-sided,
// in precision T. Its one concession: a determinant of exactly 0 (a ray in the triangle's
// plane) is rejected, not one below the paper's EPSILON of 1e-6, which would drop every
// triangle smaller than about a millimetre and make the comparison meaningless. Each
// triangle computes its barycentrics from its own first vertex and edges, so the two
// triangles of a shared edge round differently there, and a ray can slip between them.
template <class T>
bool moller_trumbore(const V3<T>& p0, const V3<T>& p1, const V3<T>& p2, const V3<T>& o,
                     const V3<T>& d, T& t) {
    const V3<T> e1 = p1 - p0, e2 = p2 - p0;
    const V3<T> pvec = cross(d, e2);
    const T det = dot(e1, pvec);
    if (det == 0) return false;
    const T inv_det = T(1) / det;
    const V3<T> tvec = o - p0;
    const T u = dot(tvec, pvec) * inv_det;
    if (u < 0 || u > 1) return false;
    const V3<T> qvec = cross(tvec, e1);
    const T v = dot(d, qvec) * inv_det;
    if (v < 0 || u + v > 1) return false;
    t = dot(e2, qvec) * inv_det;
    return t > 0;
}

// The tutorial's triangle test: where the ray meets the triangle's plane, the point is inside
// when the three triangles it makes with the edges have areas r, s, t (as fractions of the
// whole) that add up to exactly one, `r + s + t == 1.0`. In exact arithmetic that is true for
// every inside point; in floating point the sum rounds to a neighbour of 1 for many of them.
inline bool tutorial_triangle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& o,
                              const Vec3& d, double& t_hit) {
    const Vec3 n = cross(b - a, c - a);
    const double denom = dot(n, d);
    if (denom == 0) return false;
    t_hit = dot(a - o, n) / denom;
    if (!(t_hit > 0)) return false;
    const Vec3 p = o + t_hit * d;
    const double area = length(n);
    const double r = length(cross(b - p, c - p)) / area;
    const double s = length(cross(c - p, a - p)) / area;
    const double t = length(cross(a - p, b - p)) / area;
    return r + s + t == 1.0;
}

// The tutorial's ray offset: the hit point pushed a fixed distance `epsilon` along the
// geometric normal, to the side the new ray goes (the "shadow bias").
inline Vec3 fixed_offset(const detail::Surface& s, const Vec3& dir, double epsilon) {
    const Vec3 n = dot(dir, s.normal) < 0 ? -s.normal : s.normal;
    return s.point + epsilon * n;
}

}  // namespace tessera::naive
