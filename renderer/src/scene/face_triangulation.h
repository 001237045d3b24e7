// Splitting an OBJ face of more than three corners into triangles on the face's own plane,
// concave faces and keyhole faces (a hole joined to the outside by a two-way bridge) included.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/polygon.h"
#include "tessera/vec3.h"

namespace tessera::detail {

// Faces with more corners than this are split as a fan (and the reader warns): ear clipping
// costs up to the cube of the corners, and a scene must not stall a server.
inline constexpr std::size_t kMaxEarClipCorners = 2048;

// Whether the quad p0 p1 p2 p3 is split as the fan (0 1 2), (0 2 3): its diagonal 0-2 lies
// inside it, the two halves turning the same way (or one has no area). The common quad, decided
// without a projection.
inline bool quad_is_fan(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
    const Vec3 d = p2 - p0;
    return dot(cross(p1 - p0, d), cross(d, p3 - p0)) >= 0;
}

// Reuses its scratch arrays from face to face; one per reader (not thread-safe).
class FaceTriangulator {
  public:
    using Corners = std::array<std::uint32_t, 3>;  // numbers of the face's corners, 0-based

    // The triangles of the face whose corners lie at `points`, in order: always
    // points.size() - 2 of them, each wound as the face is. A convex face (every turn the same
    // way, straight ones allowed) is a fan from corner 0, as OBJ readers split it, and so is a
    // quad whose diagonal 0-2 lies inside it; any other is ear-clipped in the plane of its
    // Newell normal. Repeated and collinear corners are cut off
    // first as zero-area triangles (the World drops and counts them). Deterministic: the same
    // points give the same triangles.
    const std::vector<Corners>& triangulate(const std::vector<Vec3>& points);

  private:
    void fan(std::size_t n);
    void ear_clip(std::size_t n);

    std::vector<Corners> triangles_;
    std::vector<Point2D> flat_;
    std::vector<std::uint32_t> prev_, next_;
};

}  // namespace tessera::detail
