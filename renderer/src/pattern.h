// The surface colour of a material at a point: its colour, or the 3D checker of its pattern.
#pragma once

#include <cmath>
#include <cstdint>

#include "tessera/scene.h"

namespace tessera::detail {

// Whether floor(v) is odd. Beyond 2^53 every double is an even integer.
inline bool floor_is_odd(double v) {
    const double f = std::floor(v);
    return std::fabs(f) < 9007199254740992.0 && (static_cast<std::int64_t>(f) & 1) != 0;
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
