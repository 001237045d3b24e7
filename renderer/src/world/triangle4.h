// Four triangles tested against one ray at once (SSE), in single precision relative to the
// anchor of the object they belong to: the watertight test (Woop, Benthin, Wald 2013) with the
// conservative rejection of hits closer than the test's own rounding error (pbrt-v4, 6.5.3).
//
// Why single precision relative to an anchor: a block of four is 176 bytes (44 per triangle,
// as Embree's Triangle4), and its precision is that of the object's size, not of its distance
// from the world origin. All triangles of one object share its anchor, so a vertex shared by
// two triangles has the same coordinates in both: the test stays watertight.
#pragma once

#include <immintrin.h>

#include <bit>
#include <cmath>
#include <cstdint>

#include "tessera/vec3.h"
#include "world/float_bounds.h"

namespace tessera::detail {

inline constexpr std::uint32_t kNoTriangle = 0xffffffffu;

// Coordinates in a block are relative to the anchor and in units of 2^exponent, a power of
// two near the object's size: that scales every value of the test exactly (no digit changes),
// and keeps its products (up to the cube of the size) inside the range of float for objects
// of any size, 1e-30 as well as 1e30. `exponent` and `reach` are the object's, not only this
// block's: every block of an object has the same, so a ray gets the same local origin and
// the same rounding for all of them, and the test stays watertight across blocks.
struct alignas(16) Triangle4 {
    float v[3][3][4];           // [vertex][axis][lane], local, in block units; unused lanes 0
    std::uint32_t triangle[4];  // index into WorldData::triangle_info, or kNoTriangle
    std::uint32_t anchor = 0;   // index into WorldData::anchors
    std::int32_t exponent = 0;  // block units are 2^exponent world units
    float reach = 0;  // in block units: no vertex of the object is farther from the anchor
    std::uint32_t pad = 0;
};
static_assert(sizeof(Triangle4) == 176);

// The per-ray constants of the test: the shear that turns the direction into +z.
struct ShearRay {
    int kx, ky, kz;
    float sx, sy, sz;

    explicit ShearRay(const Vec3& dir) {
        kz = max_dimension(dir);
        kx = kz == 2 ? 0 : kz + 1;
        ky = kx == 2 ? 0 : kx + 1;
        if (dir[kz] < 0) {  // keep the winding, so that the sign tests hold
            const int t = kx;
            kx = ky;
            ky = t;
        }
        const double inv = 1.0 / dir[kz];
        sx = static_cast<float>(dir[kx] * inv);
        sy = static_cast<float>(dir[ky] * inv);
        sz = static_cast<float>(inv);
    }
};

// 2^exponent, the size of a block unit in world units, built from its bits (ldexp is a library
// call, and this runs per object a ray meets); the library only outside normal doubles.
inline double block_unit(int exponent) {
    if (exponent < -1022 || exponent > 1023) return std::ldexp(1.0, exponent);
    return std::bit_cast<double>(static_cast<std::uint64_t>(1023 + exponent) << 52);
}

// The ray origin relative to an anchor, times `inverse_unit` (a power of two, the inverse of
// the block unit: exact), rounded to float.
inline void local_origin(const Vec3& origin, const Vec3& anchor, double inverse_unit,
                         float out[3]) {
    for (int i = 0; i < 3; ++i)
        out[i] = static_cast<float>((origin[i] - anchor[i]) * inverse_unit);
}

// How far along the ray (unit `dir`) its origin may be moved, in double, before the block
// test: to twice the object's `reach` (world units) before the point nearest its anchor, or
// not at all. Rounded to float, a local origin far from the anchor would keep only the
// precision of its distance: a mesh 1e5 times its triangles' size away would be lost to
// rounding (and to the rejection of hits closer than the test's error bound, which grows
// with that distance). Moved, the origin is within a few reaches of the anchor, all hits on
// the object lie at least one reach ahead of it (so the rejection of near hits never touches
// them), and a ray that starts within twice the reach of the anchor (a ray leaving the
// object's own surface) is not moved at all.
inline double origin_shift(const Vec3& origin, const Vec3& dir, const Vec3& anchor, double reach) {
    const double ahead = dot(anchor - origin, dir) - 2 * reach;
    return ahead > 0 ? ahead : 0;
}

// Per lane: the hit parameter t in (0, tmax] and the barycentric weights of vertices 1 and 2,
// t and tmax in block units from the local origin `o`.
// Returns the mask of lanes that hit (bit i for lane i). With t_out null, only the mask: an
// occlusion test needs no division.
inline int intersect4(const Triangle4& b, const float o[3], const ShearRay& r, float tmax,
                      float t_out[4], float b1_out[4], float b2_out[4]) {
    const __m128 ox = _mm_set1_ps(o[r.kx]), oy = _mm_set1_ps(o[r.ky]), oz = _mm_set1_ps(o[r.kz]);
    const __m128 sx = _mm_set1_ps(r.sx), sy = _mm_set1_ps(r.sy), sz = _mm_set1_ps(r.sz);
    const __m128 az0 = _mm_sub_ps(_mm_load_ps(b.v[0][r.kz]), oz);
    const __m128 bz0 = _mm_sub_ps(_mm_load_ps(b.v[1][r.kz]), oz);
    const __m128 cz0 = _mm_sub_ps(_mm_load_ps(b.v[2][r.kz]), oz);
    // Translate to the origin, then shear so that the ray runs along +z.
    const __m128 ax = _mm_sub_ps(_mm_sub_ps(_mm_load_ps(b.v[0][r.kx]), ox), _mm_mul_ps(sx, az0));
    const __m128 ay = _mm_sub_ps(_mm_sub_ps(_mm_load_ps(b.v[0][r.ky]), oy), _mm_mul_ps(sy, az0));
    const __m128 bx = _mm_sub_ps(_mm_sub_ps(_mm_load_ps(b.v[1][r.kx]), ox), _mm_mul_ps(sx, bz0));
    const __m128 by = _mm_sub_ps(_mm_sub_ps(_mm_load_ps(b.v[1][r.ky]), oy), _mm_mul_ps(sy, bz0));
    const __m128 cx = _mm_sub_ps(_mm_sub_ps(_mm_load_ps(b.v[2][r.kx]), ox), _mm_mul_ps(sx, cz0));
    const __m128 cy = _mm_sub_ps(_mm_sub_ps(_mm_load_ps(b.v[2][r.ky]), oy), _mm_mul_ps(sy, cz0));
    // Edge functions: a shared edge gives exactly opposite values in its two triangles.
    const __m128 u = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
    const __m128 v = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
    const __m128 w = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));
    const __m128 zero = _mm_setzero_ps();
    const __m128 any_neg =
        _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(u, zero), _mm_cmplt_ps(v, zero)), _mm_cmplt_ps(w, zero));
    const __m128 any_pos =
        _mm_or_ps(_mm_or_ps(_mm_cmpgt_ps(u, zero), _mm_cmpgt_ps(v, zero)), _mm_cmpgt_ps(w, zero));
    const __m128 det = _mm_add_ps(_mm_add_ps(u, v), w);
    __m128 valid = _mm_andnot_ps(_mm_and_ps(any_neg, any_pos), _mm_cmpneq_ps(det, zero));
    if (_mm_movemask_ps(valid) == 0) return 0;
    const __m128 az = _mm_mul_ps(sz, az0), bz = _mm_mul_ps(sz, bz0), cz = _mm_mul_ps(sz, cz0);
    const __m128 t_scaled =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(u, az), _mm_mul_ps(v, bz)), _mm_mul_ps(w, cz));
    // t = t_scaled / det in (0, tmax), decided without dividing: flip both signs by det's.
    const __m128 sign = _mm_and_ps(det, _mm_set1_ps(-0.0f));
    const __m128 t_signed = _mm_xor_ps(t_scaled, sign);
    const __m128 det_abs = _mm_xor_ps(det, sign);
    valid = _mm_and_ps(valid,
                       _mm_and_ps(_mm_cmpgt_ps(t_signed, zero),
                                  _mm_cmple_ps(t_signed, _mm_mul_ps(_mm_set1_ps(tmax), det_abs))));
    if (_mm_movemask_ps(valid) == 0) return 0;
    // Reject hits closer than the rounding error of t itself (pbrt-v4's delta_t, times |det|
    // on both sides: t > delta_t is t_signed > bound, and needs no division).
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    auto vabs = [&](__m128 x) { return _mm_and_ps(x, abs_mask); };
    const __m128 max_zt = _mm_max_ps(_mm_max_ps(vabs(az), vabs(bz)), vabs(cz));
    const __m128 max_xt = _mm_max_ps(_mm_max_ps(vabs(ax), vabs(bx)), vabs(cx));
    const __m128 max_yt = _mm_max_ps(_mm_max_ps(vabs(ay), vabs(by)), vabs(cy));
    const __m128 delta_z = _mm_mul_ps(_mm_set1_ps(gamma_f(3)), max_zt);
    const __m128 delta_x = _mm_mul_ps(_mm_set1_ps(gamma_f(5)), _mm_add_ps(max_xt, max_zt));
    const __m128 delta_y = _mm_mul_ps(_mm_set1_ps(gamma_f(5)), _mm_add_ps(max_yt, max_zt));
    const __m128 delta_e = _mm_mul_ps(
        _mm_set1_ps(2.0f),
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(gamma_f(2)), _mm_mul_ps(max_xt, max_yt)),
                              _mm_mul_ps(delta_y, max_xt)),
                   _mm_mul_ps(delta_x, max_yt)));
    const __m128 max_e = _mm_max_ps(_mm_max_ps(vabs(u), vabs(v)), vabs(w));
    const __m128 bound = _mm_mul_ps(
        _mm_set1_ps(3.0f),
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(gamma_f(3)), _mm_mul_ps(max_e, max_zt)),
                              _mm_mul_ps(delta_e, max_zt)),
                   _mm_mul_ps(delta_z, max_e)));
    valid = _mm_and_ps(valid, _mm_cmpgt_ps(t_signed, bound));
    const int mask = _mm_movemask_ps(valid);
    if (mask == 0 || t_out == nullptr) return mask;
    // A true division, not the reciprocal estimate: rcpps rounds differently on different
    // CPUs, and every machine must find the same hits.
    const __m128 inv_det = _mm_div_ps(_mm_set1_ps(1.0f), det);
    _mm_storeu_ps(t_out, _mm_mul_ps(t_scaled, inv_det));
    _mm_storeu_ps(b1_out, _mm_mul_ps(v, inv_det));
    _mm_storeu_ps(b2_out, _mm_mul_ps(w, inv_det));
    return mask;
}

}  // namespace tessera::detail
