// The surface colour of a material at a point: its colour, or the 3D checker of its pattern.
#pragma once

#include <cmath>

#include "tessera/scene.h"

namespace tessera::detail {

// Checker of cubes of side `size`: the material's colour where floor(x/s) + floor(y/s) +
// floor(z/s) is even, the pattern's where it is odd. Parity comes from fmod of the floored
// values, which stays right beyond the range of any integer type.
inline Color surface_color(const Material& m, const Vec3& p) {
    if (!m.pattern) return m.color;
    const double s = m.pattern->size;
    const double sum = std::fmod(std::floor(p.x / s), 2.0) + std::fmod(std::floor(p.y / s), 2.0) +
                       std::fmod(std::floor(p.z / s), 2.0);
    // Each term is -1, 0 or 1 (-0 counts as 0): the sum is odd exactly when its parity is.
    return std::fmod(sum, 2.0) == 0 ? m.color : m.pattern->color;
}

}  // namespace tessera::detail
