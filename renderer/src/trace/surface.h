// The surface at a ray's closest hit, and where rays that leave it start.
#pragma once

#include <algorithm>

#include <cstdint>

#include "tessera/vec3.h"
#include "world/float_bounds.h"

namespace tessera::detail {

struct Surface {
    Vec3 point;
    Vec3 error;   // bound on the absolute error of each coordinate of `point`
    Vec3 normal;  // unit geometric normal, toward the primitive's front (outward for spheres)
    Vec3 shading_normal;  // unit, interpolated from vertex normals, same side as `normal`
    std::uint32_t material = 0;
    // For a triangle: its index in WorldData::triangle_info and the barycentrics of vertices
    // 1 and 2 at the hit, from which terminator.h lifts the origin of shadow rays.
    std::uint32_t triangle = kNoSurfaceTriangle;
    double b1 = 0, b2 = 0;
    // For a sphere of a world with item boxes: its index in WorldData::items, for the rays
    // that leave it inward (closest_hit_from_inside).
    std::uint32_t sphere_item = kNoSurfaceItem;

    static constexpr std::uint32_t kNoSurfaceTriangle = 0xffffffffu;
    static constexpr std::uint32_t kNoSurfaceItem = 0xffffffffu;
};

// Origin for a ray that leaves the surface in direction `dir`: the point pushed along the
// geometric normal, to the side `dir` goes, just past its error bound, then one ulp further
// on every moved coordinate. The offset scales with the coordinates' magnitude instead of a
// fixed epsilon, so there is neither acne far from the origin nor a light leak or a lost
// contact shadow at small scale (the bounded-error method of pbrt-v4, section 6.8.6).
inline Vec3 offset_origin(const Surface& s, const Vec3& dir) {
    const double distance = dot(abs(s.normal), s.error);
    Vec3 offset = s.normal * distance;
    if (dot(dir, s.normal) < 0) offset = -offset;
    Vec3 origin = s.point + offset;
    for (int i = 0; i < 3; ++i) {
        if (offset[i] > 0) {
            origin[i] = next_up(origin[i]);
        } else if (offset[i] < 0) {
            origin[i] = next_down(origin[i]);
        }
    }
    return origin;
}

// The two origins offset_origin() gives for one surface point, worked out once for the many
// rays that leave it (a light's samples): origin(dir) is offset_origin(s, dir).
class RayOrigins {
  public:
    RayOrigins() = default;
    explicit RayOrigins(const Surface& s)
        : normal_(s.normal),
          front_(offset_origin(s, s.normal)),
          back_(offset_origin(s, -s.normal)) {}
    const Vec3& origin(const Vec3& dir) const { return dot(dir, normal_) < 0 ? back_ : front_; }
    // How far from `p` the origins lie, at most.
    double spread(const Vec3& p) const { return std::max(length(front_ - p), length(back_ - p)); }

  private:
    Vec3 normal_, front_, back_;
};

}  // namespace tessera::detail
