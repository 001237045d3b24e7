// Where the shadow rays of a smooth-shaded triangle start: the shadow terminator fix of
// Hanika, "Hacking the Shadow Terminator" (Ray Tracing Gems II, 2021, chapter 4).
// Shadow rays start on the smooth surface the vertex normals describe, so a coarse mesh has no
// jagged dark band at its terminator (docs/architecture.md, "Correct where the textbook methods
// fail"; docs/stability.md). Only + - * are used (no libm): every machine computes the same point.
#pragma once

#include <algorithm>
#include <array>

#include "tessera/vec3.h"
#include "trace/surface.h"
#include "world/float_bounds.h"
#include "world/world_data.h"

namespace tessera::detail {

struct LiftedPoint {
    Vec3 point;
    Vec3 error;  // bound on the absolute error of each coordinate of `point`
};

// The hit point `p` (with error bound `p_error`) of a triangle with vertices `v` and unit
// vertex normals `n`, at barycentrics `b` (b[k] the weight of v[k]), lifted onto the smooth
// surface: p moved onto the tangent plane of each vertex where it lies below that plane, the
// three moves weighted by the barycentrics. Hanika writes it p + sum b_k (p - v_k -
// min(0, (p - v_k).n_k) n_k); since sum b_k (p - v_k) = 0 that is the sum below, which has no
// cancellation. "Below" is the side opposite to n_k: orient the normals toward the side the
// shadow rays leave from. The lift is never toward the back of a normal, and it is zero where
// the surface is flat or curves away (there the flat point is already above it).
inline LiftedPoint terminator_point(const std::array<Vec3, 3>& v, const std::array<Vec3, 3>& n,
                                    const std::array<double, 3>& b, const Vec3& p,
                                    const Vec3& p_error) {
    constexpr int kTerms = 8;  // generous, as for surface_at()'s own bounds
    Vec3 lift;
    double weight = 0;        // sum of |b_k| over the lifting vertices
    double magnitude = 0;     // sum of |b_k| h_k: no term of the lift is larger
    double height_error = 0;  // of the heights' own rounding, the largest
    for (int k = 0; k < 3; ++k) {
        const Vec3 to_vertex = v[k] - p;
        const double height = dot(to_vertex, n[k]);  // of the tangent plane above p
        if (!(height > 0)) continue;
        const double w = b[k] < 0 ? -b[k] : b[k];
        lift += (b[k] * height) * n[k];
        weight += w;
        magnitude += w * height;
        const Vec3 a = abs(to_vertex);
        height_error = std::max(height_error, gamma(kTerms) * (a.x + a.y + a.z));
    }
    LiftedPoint out;
    out.point = p + lift;
    // p's own error moves each height by at most the sum of its coordinates' errors (|n| <= 1
    // per coordinate); that and the heights' rounding reach the lift weighted by the |b_k|.
    const double moved =
        weight * (p_error.x + p_error.y + p_error.z + height_error) + gamma(kTerms) * magnitude;
    out.error = p_error + Vec3{moved, moved, moved} + gamma(kTerms) * abs(out.point);
    return out;
}

// The surface that shadow rays from `s` leave: for a smooth-shaded triangle, `s` with its
// point lifted onto the smooth surface on the side of `view` (the direction back toward the
// viewer), and the error bound of that point; any other surface unchanged. The shading point
// itself stays where it is: only the shadow rays' origin (offset_origin() of the result)
// moves. Where nothing lifts, the result is `s` exactly.
inline Surface shadow_surface(const WorldData& w, const Surface& s, const Vec3& view) {
    if (s.triangle == Surface::kNoSurfaceTriangle) return s;
    const TriangleInfo& info = w.triangle_info[s.triangle];
    if (info.normals == kNoNormals) return s;
    const Triangle4& block = w.triangle_blocks[info.slot / 4];
    const std::uint32_t lane = info.slot % 4;
    const double unit = block_unit(block.exponent);
    std::array<Vec3, 3> v;
    for (int k = 0; k < 3; ++k)
        v[k] = Vec3{block.v[k][0][lane], block.v[k][1][lane], block.v[k][2][lane]} * unit;
    // The hit point relative to the anchor, as surface_at() computes it.
    const Vec3 local = v[0] + s.b1 * (v[1] - v[0]) + s.b2 * (v[2] - v[0]);
    const Vec3 facing = dot(view, s.normal) < 0 ? -s.normal : s.normal;
    const std::array<Vec3, 3> normals = w.corner_normals(info.normals);
    std::array<Vec3, 3> toward;
    for (int k = 0; k < 3; ++k)
        toward[k] = dot(normals[k], facing) < 0 ? -normals[k] : normals[k];
    const LiftedPoint lifted =
        terminator_point(v, toward, {1 - s.b1 - s.b2, s.b1, s.b2}, local, s.error);
    if (lifted.point == local) return s;
    Surface out = s;
    out.point = w.anchors[block.anchor] + lifted.point;
    out.error = lifted.error + gamma(8) * abs(out.point);
    return out;
}

}  // namespace tessera::detail
