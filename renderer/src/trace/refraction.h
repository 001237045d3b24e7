// Snell's law for the refracted ray: one function, so that the tracer and the test that checks
// it against the law worked by hand use the same arithmetic.
#pragma once

#include <cmath>
#include <optional>

#include "tessera/vec3.h"

namespace tessera::detail {

// The unit direction of `dir` (unit, toward the surface) refracted at a surface of unit normal
// `n` facing the incoming ray (dot(dir, n) < 0), with eta the ratio of the index on the ray's
// side to the index beyond; nothing under total internal reflection.
inline std::optional<Vec3> refract(const Vec3& dir, const Vec3& n, double eta) {
    const double cos_i = -dot(dir, n);
    const double k = 1 - eta * eta * (1 - cos_i * cos_i);
    if (k < 0) return std::nullopt;
    return normalize(eta * dir + (eta * cos_i - std::sqrt(k)) * n);
}

}  // namespace tessera::detail
