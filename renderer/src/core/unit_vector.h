// A vector scaled to unit length without overflow or underflow: a sphere's normal at a point
// 1e200 from its centre, a triangle's normal when the cross product of its edges is 1e200.
#pragma once

#include <cmath>

#include "tessera/vec3.h"

namespace tessera::detail {

// `v` (not zero) at unit length. Where its squared length would overflow or underflow, it is
// scaled by a power of two first, which changes no digit; elsewhere normalize(v) itself.
[[gnu::cold, gnu::noinline]] inline Vec3 unit_vector_scaled(const Vec3& v, double m) {
    int exponent;
    std::frexp(m, &exponent);
    return normalize(v * std::ldexp(1.0, -exponent));
}
inline Vec3 unit_vector(const Vec3& v) {
    const double m = max_component(abs(v));
    if (m < 0x1p500 && m > 0x1p-500) return normalize(v);
    return unit_vector_scaled(v, m);
}

}  // namespace tessera::detail
