#include "world/light_buffer.h"

#include <algorithm>
#include <cmath>

namespace tessera::detail {
namespace {

// The angle (radians) by which a ray's points may be seen from the light away from its
// shading point's direction, at most: the ray starts up to `slack` off the point, so a point
// of it at distance r from the light is at most asin(slack / r) off; the buffer answers only
// when that is below kAngle / 2 for every item not near the light (r >= near_). A direction
// that far off moves the face coordinates by at most 1.5 kAngle (the projection onto a face
// stretches angles by at most 3, at the face's corners); the cells are widened by more.
constexpr double kAngle = 0x1p-12;
constexpr double kWiden = 4 * kAngle;

// The face of direction q (its largest axis, the lowest of equal ones, and its side) and
// the other two axes.
struct FaceOf {
    int axis, negative, a, b;
    explicit FaceOf(const Vec3& q) {
        axis = 0;
        for (int k = 1; k < 3; ++k) {
            if (std::abs(q[k]) > std::abs(q[axis])) axis = k;
        }
        negative = q[axis] < 0;
        a = axis == 0 ? 1 : 0;
        b = axis == 2 ? 1 : 2;
    }
};

// The cell of face coordinate c in [-1, 1], clamped to the grid (truncation is the floor
// once clamped at 0).
int cell_of(double c) {
    const double i = (c + 1) * (LightBuffer::kSide / 2.0);
    return static_cast<int>(std::clamp(i, 0.0, LightBuffer::kSide - 0.5));
}

}  // namespace

LightBuffer::LightBuffer(const Vec3& light, const std::vector<Aabb>& item_bounds) : light_(light) {
    if (item_bounds.empty() || item_bounds.size() > 64) return;
    // Near: a thousandth of the largest item, so that the slack of ordinary ray origins (a
    // few ulps of the coordinates) is far inside kAngle.
    double largest = 0;
    for (const Aabb& box : item_bounds)
        largest = std::max(largest, max_component(box.diagonal()));
    near_ = 1e-3 * largest;
    if (!(near_ > 0) || !std::isfinite(near_)) return;
    cells_.assign(6 * kSide * kSide, 0);
    for (std::size_t i = 0; i < item_bounds.size(); ++i) {
        const std::uint64_t bit = std::uint64_t{1} << i;
        const Vec3 lo = item_bounds[i].lo - light, hi = item_bounds[i].hi - light;
        const Vec3 gap = max(max(lo, -hi), Vec3{0, 0, 0});  // from the light to the box
        if (!(length(gap) >= near_)) {                      // NaN too
            near_items_ |= bit;
            continue;
        }
        for (int face = 0; face < 6; ++face) {
            const int axis = face / 2, sign = face % 2 ? -1 : 1;
            const int a = axis == 0 ? 1 : 0, b = axis == 2 ? 1 : 2;
            // Distances along the face's axis over the box, on the face's side.
            const double d0 = sign > 0 ? lo[axis] : -hi[axis];
            const double d1 = sign > 0 ? hi[axis] : -lo[axis];
            if (!(d1 > 0)) continue;  // the box lies behind this face
            // The box's directions as face coordinates: over a box where the distance
            // is positive, x / d is smallest and largest at corners. A box reaching the
            // light's plane of this axis spreads over the whole face.
            double u0 = -1, u1 = 1, v0 = -1, v1 = 1;
            if (d0 > 0) {
                u0 = v0 = INFINITY;
                u1 = v1 = -INFINITY;
                for (const double d : {d0, d1}) {
                    for (const double x : {lo[a], hi[a]}) {
                        u0 = std::min(u0, x / d);
                        u1 = std::max(u1, x / d);
                    }
                    for (const double y : {lo[b], hi[b]}) {
                        v0 = std::min(v0, y / d);
                        v1 = std::max(v1, y / d);
                    }
                }
            }
            if (u0 - kWiden > 1 || u1 + kWiden < -1 || v0 - kWiden > 1 || v1 + kWiden < -1)
                continue;
            for (int cv = cell_of(v0 - kWiden); cv <= cell_of(v1 + kWiden); ++cv) {
                for (int cu = cell_of(u0 - kWiden); cu <= cell_of(u1 + kWiden); ++cu)
                    cells_[(face * kSide + cv) * kSide + cu] |= bit;
            }
        }
    }
}

bool LightBuffer::candidates(const Vec3& point, double slack, std::uint64_t& mask) const {
    if (cells_.empty() || !(slack <= kAngle * near_ * 0.5)) return false;
    const Vec3 q = point - light_;
    const FaceOf f(q);
    const double d = std::abs(q[f.axis]);
    if (!(d > 0)) return false;
    // (One division: the cells' margin covers the product's rounding.)
    const double inv = 1 / d;
    const int face = 2 * f.axis + f.negative;
    mask = cells_[(face * kSide + cell_of(q[f.b] * inv)) * kSide + cell_of(q[f.a] * inv)] |
           near_items_;
    return true;
}

}  // namespace tessera::detail
