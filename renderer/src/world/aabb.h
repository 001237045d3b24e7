// Axis-aligned bounding boxes.
#pragma once

#include <limits>

#include "tessera/vec3.h"

namespace tessera::detail {

struct Aabb {
    Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
            std::numeric_limits<double>::infinity()};
    Vec3 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity()};

    bool empty() const { return lo.x > hi.x; }
    void extend(const Vec3& p) {
        lo = min(lo, p);
        hi = max(hi, p);
    }
    void extend(const Aabb& b) {
        lo = min(lo, b.lo);
        hi = max(hi, b.hi);
    }
    Vec3 centroid() const { return (lo + hi) * 0.5; }
    Vec3 diagonal() const { return hi - lo; }
    // Half the surface area (all that the SAH needs: ratios of areas).
    double half_area() const {
        if (empty()) return 0;
        const Vec3 d = diagonal();
        return d.x * d.y + d.y * d.z + d.z * d.x;
    }
};

}  // namespace tessera::detail
