// The surface colour of a material at a point: its colour, or the 3D checker of its pattern.
#pragma once

#include <cmath>
#include <cstdint>

#include "tessera/scene.h"

namespace tessera::detail {

// Whether floor(v) is odd. Beyond 2^53 every double is an even integer. (Floor by hand:
// without SSE4.1, the baseline this is built for, std::floor is a library call, and this
// runs for every shading point and every transparent crossing of a checkered surface.)
inline bool floor_is_odd(double v) {
    if (!(std::fabs(v) < 9007199254740992.0)) return false;  // NaN too
    auto i = static_cast<std::int64_t>(v);                   // toward zero: exact
    if (static_cast<double>(i) > v) --i;                     // a negative fraction
    return (i & 1) != 0;
}

// Checker of cubes of side `size`: the material's colour where floor(x/s) + floor(y/s) +
// floor(z/s) is even, the pattern's where it is odd.
inline Color surface_color(const Material& m, const Vec3& p) {
    if (!m.pattern) return m.color;
    const double s = m.pattern->size;
    const bool odd = floor_is_odd(p.x / s) != (floor_is_odd(p.y / s) != floor_is_odd(p.z / s));
    return odd ? m.pattern->color : m.color;
}

}  // namespace tessera::detail
