// The 4-wide BVH the tracer traverses: each node holds the boxes of up to four children in
// single precision, laid out for one SSE test of all four against a ray. It is made by
// collapsing the binary SAH tree of bvh.h (Wald, Benthin, Boulos, "Getting Rid of Packets",
// 2008; the layout of Embree's BVH4).
#pragma once

#include <immintrin.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "core/ray.h"
#include "world/aabb.h"
#include "world/bvh.h"
#include "world/float_bounds.h"
#include "world/large_allocator.h"

namespace tessera::detail {

struct alignas(64) Bvh4Node {
    float lo[3][4];  // [axis][child]; an empty slot has lo = +inf, hi = -inf
    float hi[3][4];
    std::uint32_t child[4];  // a node index, or a leaf (kLeafBit | first << 4 | count)
    std::uint32_t pad[4];

    static constexpr std::uint32_t kLeafBit = 0x80000000u;
    static constexpr std::uint32_t kEmpty = kLeafBit;  // a leaf of no items
    static bool is_leaf(std::uint32_t c) { return (c & kLeafBit) != 0; }
    static std::uint32_t leaf(std::uint32_t first, std::uint32_t count) {
        return kLeafBit | first << 4 | count;
    }
    static std::uint32_t leaf_first(std::uint32_t c) { return (c & ~kLeafBit) >> 4; }
    static std::uint32_t leaf_count(std::uint32_t c) { return c & 15u; }
};
static_assert(sizeof(Bvh4Node) == 128);

class Bvh4 {
  public:
    // Most items of one leaf (the binary tree's leaves hold at most Bvh::kMaxLeaf primitives,
    // and grouping into triangle blocks only lowers the count).
    static constexpr std::uint32_t kMaxLeafItems = 15;
    // A node pushes at most three entries, once per level.
    static constexpr int kStackSize = Bvh::kDepthBound * 3;

    // Collapses `bvh`. emit_leaf(first, count) is called for each binary leaf, in order, with
    // the range of bvh.order() it covers, and returns the range of items it became.
    struct ItemRange {
        std::uint32_t first, count;
    };
    static Bvh4 collapse(const Bvh& bvh,
                         const std::function<ItemRange(std::uint32_t, std::uint32_t)>& emit_leaf);

    const LargeVector<Bvh4Node>& nodes() const { return nodes_; }
    bool empty() const { return nodes_.empty(); }

  private:
    LargeVector<Bvh4Node> nodes_;
};

// A ray prepared for box tests in single precision, and still conservative for the double
// ray it stands for: the origin is rounded down or up per axis, whichever makes the near
// distance smaller and the far one larger, and the interval is widened by the rounding of the
// test itself (Ize, "Robust BVH Ray Traversal", JCGT 2013). So no box the double ray enters is
// ever missed. The widening is folded into the reciprocals, one for the near planes made a
// little smaller and one for the far planes a little larger, so that the test spends no
// multiplication on it after its slabs (each node's test is one step of a chain of dependent
// steps down the tree, and its length is what a ray waits on).
struct BoxRay {
    __m128 near_origin[3], far_origin[3], inv_near[3], inv_far[3];
    int near_is_lo[3];

    // The factors of the folded widening: Ize's 1 -/+ 2 gamma(3) for the rounding of the
    // subtraction, the product and the reciprocal, with three roundings more (of the folded
    // product, and of these factors' own products with the reciprocal) to spare.
    static constexpr float kShrink = 1 - 2 * gamma_f(6), kGrow = 1 + 2 * gamma_f(6);

    BoxRay() = default;
    explicit BoxRay(const Ray& r) {
        // One single-precision division for all three reciprocals: two roundings (of the
        // direction, then of its reciprocal), covered with the others by the widening.
        alignas(16) float inv_d[4];
        _mm_store_ps(inv_d,
                     _mm_div_ps(_mm_set1_ps(1.0f), _mm_set_ps(1.0f, static_cast<float>(r.dir.z),
                                                              static_cast<float>(r.dir.y),
                                                              static_cast<float>(r.dir.x))));
        alignas(16) float down[4], up[4];
        round_outward(r.origin, down, up);
        for (int a = 0; a < 3; ++a) {
            const float inv = inv_d[a];
            near_is_lo[a] = !(inv < 0);
            near_origin[a] = _mm_set1_ps(near_is_lo[a] ? up[a] : down[a]);
            far_origin[a] = _mm_set1_ps(near_is_lo[a] ? down[a] : up[a]);
            inv_near[a] = _mm_set1_ps(inv * kShrink);
            inv_far[a] = _mm_set1_ps(inv * kGrow);
        }
    }

    // float_down() and float_up() of the three coordinates of `p` into down[0..2] and
    // up[0..2], the same bits, four lanes at a time and without a branch: every ray that
    // walks the tree starts here, and the scalar forms' branches were a sixth of a reflection
    // ray's walk on a small scene.
    static void round_outward(const Vec3& p, float* down, float* up) {
        const __m128d xy = _mm_set_pd(p.y, p.x), zz = _mm_set_pd(0.0, p.z);
        const __m128 f = _mm_movelh_ps(_mm_cvtpd_ps(xy), _mm_cvtpd_ps(zz));  // nearest
        const __m128d back_xy = _mm_cvtps_pd(f), back_zz = _mm_cvtps_pd(_mm_movehl_ps(f, f));
        // Per lane: the float rounded above the double (its float below is `down`), or below
        // it (its float above is `up`). The doubles' masks, packed to four 32-bit lanes.
        const __m128 above =
            _mm_shuffle_ps(_mm_castpd_ps(_mm_cmpgt_pd(back_xy, xy)),
                           _mm_castpd_ps(_mm_cmpgt_pd(back_zz, zz)), _MM_SHUFFLE(2, 0, 2, 0));
        const __m128 below =
            _mm_shuffle_ps(_mm_castpd_ps(_mm_cmplt_pd(back_xy, xy)),
                           _mm_castpd_ps(_mm_cmplt_pd(back_zz, zz)), _MM_SHUFFLE(2, 0, 2, 0));
        const __m128 sign = _mm_set1_ps(-0.0f);
        const __m128 next_down = _mm_xor_ps(next_up4(_mm_xor_ps(f, sign)), sign);
        _mm_store_ps(down, _mm_or_ps(_mm_and_ps(above, next_down), _mm_andnot_ps(above, f)));
        _mm_store_ps(up, _mm_or_ps(_mm_and_ps(below, next_up4(f)), _mm_andnot_ps(below, f)));
    }

    // next_up() of four floats: the bit pattern one step away from zero for a positive
    // value, toward it for a negative one, and the smallest subnormal for either zero.
    static __m128 next_up4(__m128 f) {
        const __m128i bits = _mm_castps_si128(f);
        const __m128i positive = _mm_castps_si128(_mm_cmpgt_ps(f, _mm_setzero_ps()));
        // +1 where positive, -1 elsewhere.
        const __m128i step =
            _mm_sub_epi32(_mm_and_si128(positive, _mm_set1_epi32(2)), _mm_set1_epi32(1));
        const __m128i zero = _mm_castps_si128(_mm_cmpeq_ps(f, _mm_setzero_ps()));
        const __m128i stepped = _mm_add_epi32(bits, step);
        return _mm_castsi128_ps(
            _mm_or_si128(_mm_and_si128(zero, _mm_set1_epi32(1)), _mm_andnot_si128(zero, stepped)));
    }
};

// Entry distances of the ray into the node's four boxes (in `tnear`), and the mask of those
// it enters before `tmax`. NaN (0 * inf, an origin on a slab of a ray along it) is ignored.
// (A near distance below 0 or a far one below 0 ends as 0 or as a miss, so the widening may
// move negative distances either way.)
inline int hit_children(const Bvh4Node& n, const BoxRay& r, __m128 tmax, __m128& tnear) {
    __m128 t0 = _mm_setzero_ps(), t1 = tmax;
    for (int a = 0; a < 3; ++a) {
        const __m128 near_bound = _mm_load_ps(r.near_is_lo[a] ? n.lo[a] : n.hi[a]);
        const __m128 far_bound = _mm_load_ps(r.near_is_lo[a] ? n.hi[a] : n.lo[a]);
        const __m128 tn = _mm_mul_ps(_mm_sub_ps(near_bound, r.near_origin[a]), r.inv_near[a]);
        const __m128 tf = _mm_mul_ps(_mm_sub_ps(far_bound, r.far_origin[a]), r.inv_far[a]);
        // maxps / minps return the second operand when the first is NaN.
        t0 = _mm_max_ps(tn, t0);
        t1 = _mm_min_ps(tf, t1);
    }
    tnear = t0;
    return _mm_movemask_ps(_mm_cmple_ps(t0, t1));
}

}  // namespace tessera::detail
