// Walking the 4-wide BVH: one ray, or a packet of coherent rays that share the work of the
// upper levels. Both only decide which leaves a ray may reach; what happens in a leaf is the
// caller's, so a packet gives each ray exactly the answer it would get alone.
#pragma once

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>

#include "core/ray.h"
#include "world/bvh4.h"
#include "world/triangle4.h"
#include "world/world_data.h"

namespace tessera::detail {

// Most rays in a packet.
inline constexpr int kPacketSize = 16;

// The ray as the leaf tests want it: the double ray, its shear for the triangle blocks, and
// the origin in the block coordinates of the last block tested (blocks of one object follow
// one another in a leaf, so it is seldom recomputed), moved along the ray toward the object
// when it starts far from it (origin_shift). to_ray() turns a block's t back into the ray's,
// local_limit() the ray's limit into a block's. Both are made only when a block is met: many
// rays meet none.
class LeafRay {
  public:
    explicit LeafRay(const Ray& r) : ray(r) {}

    const Ray& ray;

    const ShearRay& shear() {
        if (!shear_) shear_.emplace(ray.dir);
        return *shear_;
    }
    // The local origin for `block`.
    const float* local_origin(const WorldData& w, const Triangle4& block) {
        if (block.anchor != anchor_) {
            anchor_ = block.anchor;
            unit_ = block_unit(block.exponent);
            inverse_unit_ = block_unit(-block.exponent);
            const Vec3& anchor = w.anchors[anchor_];
            shift_ = origin_shift(ray.origin, ray.dir, anchor, block.reach * unit_);
            detail::local_origin(shift_ > 0 ? ray.origin + shift_ * ray.dir : ray.origin, anchor,
                                 inverse_unit_, local_);
        }
        return local_;
    }
    // A block's t (from the last local origin) as a t on the ray: exactly t itself for an
    // origin not moved and a block in world units.
    double to_ray(float t) const { return shift_ + t * unit_; }
    // The limit `tmax` on the ray as a limit in the last block's units from its local origin,
    // rounded up (nothing before tmax is lost) or down (nothing at or beyond it is found).
    float local_limit_up(double tmax) const {
        if (shift_ > 0) {
            tmax -= shift_;
            if (std::isfinite(tmax)) tmax = next_up(tmax);  // the subtraction's rounding
        }
        return float_up(tmax * inverse_unit_);
    }
    float local_limit_down(double tmax) const {
        if (shift_ > 0) {
            tmax -= shift_;
            if (std::isfinite(tmax)) tmax = next_down(tmax);
        }
        return float_down(tmax * inverse_unit_);
    }
    // The limit as the transmittance test has it: the nearest float, then compared in double.
    float local_limit_nearest(double tmax) const {
        return shift_ > 0 ? local_limit_up(tmax) : static_cast<float>(tmax * inverse_unit_);
    }

  private:
    std::optional<ShearRay> shear_;
    std::uint32_t anchor_ = 0xffffffffu;
    double shift_ = 0;
    double unit_ = 1, inverse_unit_ = 1;  // powers of two: scaling by them is exact
    float local_[3];
};

// An entry of a traversal stack: a child (node or leaf) and a lower bound of the distance at
// which the ray, or some ray of the packet, enters it.
struct TraversalEntry {
    std::uint32_t child;
    float tnear;
};

// Fetches a node (two cache lines) ahead of its visit: on a large scene the traversal waits on
// memory more than it computes.
inline void prefetch(const Bvh4Node& node) {
    const char* p = reinterpret_cast<const char*>(&node);
    _mm_prefetch(p, _MM_HINT_T0);
    _mm_prefetch(p + 64, _MM_HINT_T0);
}

// Sorts the entered children of a node by entry distance, farthest first, into `out`;
// returns their number. Empty leaves are dropped; the inner ones are prefetched.
inline int sort_children(const Bvh4Node* nodes, const Bvh4Node& node, int mask, const float tn[4],
                         TraversalEntry out[4]) {
    int n = 0;
    for (; mask != 0; mask &= mask - 1) {
        const int i = __builtin_ctz(static_cast<unsigned>(mask));
        if (node.child[i] == Bvh4Node::kEmpty) continue;
        if (!Bvh4Node::is_leaf(node.child[i])) prefetch(nodes[node.child[i]]);
        const TraversalEntry e{node.child[i], tn[i]};
        int j = n++;
        for (; j > 0 && out[j - 1].tnear < e.tnear; --j)
            out[j] = out[j - 1];
        out[j] = e;
    }
    return n;
}

// Walks the BVH for one ray: visit(first, count, tmax) for every leaf whose box the ray
// enters before tmax, nearer boxes first; visit may shrink tmax, and
// returns true to stop.
template <class Visit>
void traverse(const Bvh4& bvh, const Ray& ray, double& tmax, Visit&& visit) {
    if (bvh.empty()) return;
    const BoxRay box_ray(ray);
    const Bvh4Node* nodes = bvh.nodes().data();
    TraversalEntry stack[Bvh4::kStackSize + 3];  // room for the unconditional stores below
    int top = 0;
    TraversalEntry current{0, 0.0f};
    for (;;) {
        if (Bvh4Node::is_leaf(current.child)) {
            if (visit(Bvh4Node::leaf_first(current.child), Bvh4Node::leaf_count(current.child),
                      tmax)) {
                return;
            }
        } else {
            const Bvh4Node& node = nodes[current.child];
            __m128 tnear4;
            const int mask = hit_children(node, box_ray, _mm_set1_ps(float_up(tmax)), tnear4);
            alignas(16) float tn[4];
            _mm_store_ps(tn, tnear4);
            TraversalEntry h[4] = {};
            const int n = sort_children(nodes, node, mask, tn, h);
            if (n > 0) {
                // All but the nearest wait on the stack: three unconditional stores (a loop
                // here would become a call to memcpy); the nearest is visited next.
                stack[top] = h[0];
                stack[top + 1] = h[1];
                stack[top + 2] = h[2];
                top += n - 1;
                current = h[n - 1];
                continue;
            }
        }
        // The next waiting entry the ray can still reach.
        do {
            if (top == 0) return;
            current = stack[--top];
        } while (current.tnear > float_up(tmax));
    }
}

// Walks the BVH for a search that may stop at any hit (an occlusion or transmittance test,
// whose limit never changes): the leaves a node's box test enters are visited at once, in
// the order of its slots, and only its inner children wait on the stack; visit(first, count)
// returns true to stop. Nothing is sorted, and a leaf takes no trip through the stack.
template <class Visit>
void traverse_any(const Bvh4& bvh, const Ray& ray, double tmax, Visit&& visit) {
    if (bvh.empty()) return;
    const BoxRay box_ray(ray);
    const __m128 tmax4 = _mm_set1_ps(float_up(tmax));
    const Bvh4Node* nodes = bvh.nodes().data();
    // Each node puts at most four inner children on the stack and takes one off.
    std::uint32_t stack[Bvh4::kStackSize + 4];
    int top = 0;
    std::uint32_t current = 0;
    for (;;) {
        const Bvh4Node& node = nodes[current];
        __m128 tnear4;
        for (int mask = hit_children(node, box_ray, tmax4, tnear4); mask != 0; mask &= mask - 1) {
            const std::uint32_t child = node.child[__builtin_ctz(static_cast<unsigned>(mask))];
            if (Bvh4Node::is_leaf(child)) {
                if (visit(Bvh4Node::leaf_first(child), Bvh4Node::leaf_count(child))) return;
            } else {
                prefetch(nodes[child]);
                stack[top++] = child;
            }
        }
        if (top == 0) return;
        current = stack[--top];
    }
}

// For a packet's walk: bit 16 c of the result for each child c in a node's hit mask `h`, so
// that a ray's hit mask, spread and shifted by the ray's index, puts each child's rays in 16
// bits of their own.
inline std::uint64_t spread_children(int h) {
    static constexpr auto table = [] {
        std::array<std::uint64_t, 16> t{};
        for (int m = 0; m < 16; ++m) {
            for (int c = 0; c < 4; ++c) {
                if ((m >> c) & 1) t[m] |= std::uint64_t{1} << (16 * c);
            }
        }
        return t;
    }();
    return table[h];
}

// The box tests of a packet's rays against a node, one ray at a time (SSE): for each ray i
// of `active`, the children c of `node` it enters before its limit, as bits 16 c + i.
class PacketBoxTests {
  public:
    PacketBoxTests(const Ray* rays, const double* tmax, int count) {
        for (int i = 0; i < count; ++i) {
            box_rays_[i] = BoxRay(rays[i]);
            limit_[i] = _mm_set1_ps(float_up(tmax[i]));
        }
    }

    std::uint64_t entered(const Bvh4Node& node, unsigned active) const {
        std::uint64_t child_rays = 0;
        for (unsigned m = active; m != 0; m &= m - 1) {
            const int i = __builtin_ctz(m);
            __m128 tnear4;
            child_rays |= spread_children(hit_children(node, box_rays_[i], limit_[i], tnear4)) << i;
        }
        return child_rays;
    }

  private:
    BoxRay box_rays_[kPacketSize];
    __m128 limit_[kPacketSize];
};

// The same tests two rays at a time, with AVX where the processor has it: ray 2p in the low
// half of each 256-bit register and ray 2p + 1 in the high half, the node's four boxes in
// both. The same operations on the same values as PacketBoxTests, lane by lane, so the same
// bits (tested). Where the two rays of a pair face an axis from opposite sides, each half
// loads its own planes.
class PacketBoxTestsAvx {
  public:
    [[gnu::target("avx")]] PacketBoxTestsAvx(const Ray* rays, const double* tmax, int count) {
        for (int p = 0; p < (count + 1) / 2; ++p) {
            // An odd count's last ray is its own partner: the partner is never active, and
            // its bits are masked off.
            const int i = 2 * p, j = std::min(i + 1, count - 1);
            const BoxRay a(rays[i]);
            const BoxRay b = j > i ? BoxRay(rays[j]) : a;
            Pair& pair = pairs_[p];
            for (int k = 0; k < 3; ++k) {
                pair.near_origin[k] = _mm256_set_m128(b.near_origin[k], a.near_origin[k]);
                pair.far_origin[k] = _mm256_set_m128(b.far_origin[k], a.far_origin[k]);
                pair.inv_near[k] = _mm256_set_m128(b.inv_near[k], a.inv_near[k]);
                pair.inv_far[k] = _mm256_set_m128(b.inv_far[k], a.inv_far[k]);
                pair.near_is_lo[k][0] = a.near_is_lo[k];
                pair.near_is_lo[k][1] = b.near_is_lo[k];
            }
            pair.limit =
                _mm256_set_m128(_mm_set1_ps(float_up(tmax[j])), _mm_set1_ps(float_up(tmax[i])));
        }
    }

    [[gnu::target("avx")]] std::uint64_t entered(const Bvh4Node& node, unsigned active) const {
        std::uint64_t child_rays = 0;
        // Bit 2p for each pair with a ray still active.
        for (unsigned m = (active | active >> 1) & 0x5555u; m != 0; m &= m - 1) {
            const int i = __builtin_ctz(m);
            const Pair& pair = pairs_[i / 2];
            __m256 t0 = _mm256_setzero_ps(), t1 = pair.limit;
            for (int k = 0; k < 3; ++k) {
                const bool lo_a = pair.near_is_lo[k][0], lo_b = pair.near_is_lo[k][1];
                __m256 near_bound, far_bound;
                if (lo_a == lo_b) {
                    near_bound = _mm256_broadcast_ps(
                        reinterpret_cast<const __m128*>(lo_a ? node.lo[k] : node.hi[k]));
                    far_bound = _mm256_broadcast_ps(
                        reinterpret_cast<const __m128*>(lo_a ? node.hi[k] : node.lo[k]));
                } else {
                    near_bound = _mm256_set_m128(_mm_load_ps(lo_b ? node.lo[k] : node.hi[k]),
                                                 _mm_load_ps(lo_a ? node.lo[k] : node.hi[k]));
                    far_bound = _mm256_set_m128(_mm_load_ps(lo_b ? node.hi[k] : node.lo[k]),
                                                _mm_load_ps(lo_a ? node.hi[k] : node.lo[k]));
                }
                const __m256 tn =
                    _mm256_mul_ps(_mm256_sub_ps(near_bound, pair.near_origin[k]), pair.inv_near[k]);
                const __m256 tf =
                    _mm256_mul_ps(_mm256_sub_ps(far_bound, pair.far_origin[k]), pair.inv_far[k]);
                t0 = _mm256_max_ps(tn, t0);  // as hit_children(): the second operand on NaN
                t1 = _mm256_min_ps(tf, t1);
            }
            const int h = _mm256_movemask_ps(_mm256_cmp_ps(t0, t1, _CMP_LE_OS));  // as cmpleps
            child_rays |= spread_children(h & 15) << i | spread_children(h >> 4) << (i + 1);
        }
        // The partners of active rays were tested too: their bits go.
        return child_rays & (std::uint64_t{active} * 0x0001000100010001ull);
    }

  private:
    struct Pair {
        __m256 near_origin[3], far_origin[3], inv_near[3], inv_far[3], limit;
        bool near_is_lo[3][2];
    };
    Pair pairs_[kPacketSize / 2];
};

// Whether this processor (and its operating system) runs AVX: asked once.
inline bool cpu_has_avx() {
    static const bool has = __builtin_cpu_supports("avx");
    return has;
}

// Walks the BVH for a packet of searches that may stop at any hit (occlusion or
// transmittance; their limits `tmax` never change), each ray by its own box tests, so each
// ray visits exactly the nodes and leaves traverse_any() would show it; the rays share the
// fetches of nodes (docs/architecture.md, "Fast": shadow rays). Search has done() and
// visit_leaf(first, count). Tests is PacketBoxTests or PacketBoxTestsAvx (the same answers).
template <class Tests, class Search>
[[gnu::always_inline]] inline void traverse_packet_any_with(const Bvh4& bvh, const Ray* rays,
                                                            const double* tmax,
                                                            Search* const* search, int count) {
    static_assert(kPacketSize <= 16, "a child's rays are 16 bits of a 64-bit word");
    if (bvh.empty()) return;
    unsigned done = 0;
    for (int i = 0; i < count; ++i) {
        if (search[i]->done()) done |= 1u << i;
    }
    const unsigned all = (1u << count) - 1;
    struct Entry {
        std::uint32_t node;
        unsigned rays;
    };
    // Each node puts at most four inner children on the stack and takes one off.
    Entry stack[Bvh4::kStackSize + 4];
    int top = 0;
    Entry current{0, all & ~done};
    if (current.rays == 0) return;
    const Tests tests(rays, tmax, count);
    const Bvh4Node* nodes = bvh.nodes().data();
    for (;;) {
        const Bvh4Node& node = nodes[current.node];
        const std::uint64_t child_rays = tests.entered(node, current.rays);
        for (int c = 0; c < 4; ++c) {
            const auto entered = static_cast<unsigned>(child_rays >> (16 * c)) & 0xffffu;
            if (entered == 0) continue;
            const std::uint32_t child = node.child[c];
            if (!Bvh4Node::is_leaf(child)) {
                prefetch(nodes[child]);
                stack[top++] = {child, entered};
                continue;
            }
            if (child == Bvh4Node::kEmpty) continue;
            for (unsigned m = entered & ~done; m != 0; m &= m - 1) {
                const int i = __builtin_ctz(m);
                search[i]->visit_leaf(Bvh4Node::leaf_first(child), Bvh4Node::leaf_count(child));
                if (search[i]->done()) done |= 1u << i;
            }
            if (done == all) return;
        }
        // The next waiting entry with a ray still searching.
        do {
            if (top == 0) return;
            current = stack[--top];
            current.rays &= ~done;
        } while (current.rays == 0);
    }
}

// The walk compiled for AVX as a whole, so that its box tests inline into it.
template <class Search>
[[gnu::target("avx")]] void traverse_packet_any_avx(const Bvh4& bvh, const Ray* rays,
                                                    const double* tmax, Search* const* search,
                                                    int count) {
    traverse_packet_any_with<PacketBoxTestsAvx>(bvh, rays, tmax, search, count);
}

template <class Search>
void traverse_packet_any(const Bvh4& bvh, const Ray* rays, const double* tmax,
                         Search* const* search, int count) {
    if (cpu_has_avx()) {
        traverse_packet_any_avx(bvh, rays, tmax, search, count);
    } else {
        traverse_packet_any_with<PacketBoxTests>(bvh, rays, tmax, search, count);
    }
}

// A packet's rays as intervals for the box test: per axis, the origin that makes the near
// distance smallest and the one that makes the far distance largest (from the rays' own
// conservatively rounded origins), and the range of reciprocal directions. Every ray of the
// packet has the same direction sign on every axis, so a ray's entry distance into a box is at
// least the smallest product over the near-side interval and its exit at most the largest
// over the far side: a box no ray can enter is rejected by one test for all of them.
struct PacketFrustum {
    // The reciprocals' ranges, for the near planes and for the far ones (BoxRay's folded
    // widening).
    __m128 near_origin[3], far_origin[3], near_inv_lo[3], near_inv_hi[3], far_inv_lo[3],
        far_inv_hi[3];
    int near_is_lo[3];
};

// Whether the rays agree in sign on every axis (and none runs exactly along an axis plane),
// as the interval test needs; fills the frustum if so.
inline bool make_frustum(const BoxRay* rays, int count, PacketFrustum& f) {
    for (int a = 0; a < 3; ++a) {
        const int sign = rays[0].near_is_lo[a];
        float near_o = _mm_cvtss_f32(rays[0].near_origin[a]);
        float far_o = _mm_cvtss_f32(rays[0].far_origin[a]);
        float near_lo = _mm_cvtss_f32(rays[0].inv_near[a]), near_hi = near_lo;
        float far_lo = _mm_cvtss_f32(rays[0].inv_far[a]), far_hi = far_lo;
        for (int i = 0; i < count; ++i) {
            const float inv_near = _mm_cvtss_f32(rays[i].inv_near[a]);
            const float inv_far = _mm_cvtss_f32(rays[i].inv_far[a]);
            if (rays[i].near_is_lo[a] != sign || !std::isfinite(inv_far)) return false;
            near_lo = std::min(near_lo, inv_near);
            near_hi = std::max(near_hi, inv_near);
            far_lo = std::min(far_lo, inv_far);
            far_hi = std::max(far_hi, inv_far);
            // The near plane is closest seen from the origin farthest along the direction.
            const float n = _mm_cvtss_f32(rays[i].near_origin[a]);
            const float fo = _mm_cvtss_f32(rays[i].far_origin[a]);
            near_o = sign ? std::max(near_o, n) : std::min(near_o, n);
            far_o = sign ? std::min(far_o, fo) : std::max(far_o, fo);
        }
        f.near_is_lo[a] = sign;
        f.near_origin[a] = _mm_set1_ps(near_o);
        f.far_origin[a] = _mm_set1_ps(far_o);
        f.near_inv_lo[a] = _mm_set1_ps(near_lo);
        f.near_inv_hi[a] = _mm_set1_ps(near_hi);
        f.far_inv_lo[a] = _mm_set1_ps(far_lo);
        f.far_inv_hi[a] = _mm_set1_ps(far_hi);
    }
    return true;
}

// The boxes of `n` some ray of the packet may enter before `tmax`, and a lower bound of their
// entry distances; widened as the single-ray test is.
inline int packet_hits_children(const Bvh4Node& n, const PacketFrustum& f, __m128 tmax,
                                __m128& tnear) {
    __m128 t0 = _mm_setzero_ps(), t1 = tmax;
    for (int a = 0; a < 3; ++a) {
        const __m128 near_bound = _mm_load_ps(f.near_is_lo[a] ? n.lo[a] : n.hi[a]);
        const __m128 far_bound = _mm_load_ps(f.near_is_lo[a] ? n.hi[a] : n.lo[a]);
        const __m128 dn = _mm_sub_ps(near_bound, f.near_origin[a]);
        const __m128 df = _mm_sub_ps(far_bound, f.far_origin[a]);
        // x * inv over inv in [lo, hi] is smallest and largest at the ends of the interval.
        const __m128 tn =
            _mm_min_ps(_mm_mul_ps(dn, f.near_inv_lo[a]), _mm_mul_ps(dn, f.near_inv_hi[a]));
        const __m128 tf =
            _mm_max_ps(_mm_mul_ps(df, f.far_inv_lo[a]), _mm_mul_ps(df, f.far_inv_hi[a]));
        t0 = _mm_max_ps(tn, t0);
        t1 = _mm_min_ps(tf, t1);
    }
    tnear = t0;
    return _mm_movemask_ps(_mm_cmple_ps(t0, t1));
}

// Whether packets pay on this BVH: on a small one (a few dozen nodes: a handful of spheres and
// polygons, a mesh of a few hundred triangles) there is little traversal to share, and
// setting up a packet (a box ray for each, the frustum, each ray's own leaf tests) costs more
// than it saves. Measured with an area light's shadow rays: 7% slower with packets at 4
// nodes, even at about 30, 5% faster at 69 and 25% at 2,000.
inline constexpr std::size_t kPacketMinNodes = 32;
inline bool packets_pay(const Bvh4& bvh) {
    return bvh.nodes().size() >= kPacketMinNodes;
}

// Walks the BVH for a packet of rays, each with its own search for the closest hit (searches
// that may stop at any hit take traverse_packet_any()): a Search has `tmax` (its current
// limit, which only shrinks) and visit_leaf(first, count). Leaves are
// offered to every ray whose own box test enters them, so each search sees at least the
// leaves the single-ray traversal would show it. Returns false, having walked nothing, when
// the rays are not coherent enough for a packet (the caller then goes ray by ray).
template <class Search>
bool traverse_packet(const Bvh4& bvh, const Ray* rays, Search* const* search, int count) {
    BoxRay box_rays[kPacketSize];
    for (int i = 0; i < count; ++i)
        box_rays[i] = BoxRay(rays[i]);
    PacketFrustum frustum;
    if (bvh.empty() || count < 2 || !make_frustum(box_rays, count, frustum)) return false;
    // The farthest any ray still looks.
    auto packet_tmax = [&] {
        double m = search[0]->tmax;
        for (int i = 1; i < count; ++i)
            m = std::max(m, search[i]->tmax);
        return float_up(m);
    };
    const Bvh4Node* nodes = bvh.nodes().data();
    TraversalEntry stack[Bvh4::kStackSize + 3];
    int top = 0;
    stack[top++] = {0, 0.0f};
    float tmax_f = packet_tmax();  // changes only when leaves are visited
    while (top > 0) {
        const TraversalEntry e = stack[--top];
        if (e.tnear > tmax_f) continue;
        const Bvh4Node& node = nodes[e.child];
        __m128 tnear4;
        const int mask = packet_hits_children(node, frustum, _mm_set1_ps(tmax_f), tnear4);
        alignas(16) float tn[4];
        _mm_store_ps(tn, tnear4);
        TraversalEntry h[4] = {};
        const int n = sort_children(nodes, node, mask, tn, h);
        int leaves = 0;
        for (int c = 0; c < 4; ++c) {
            if (((mask >> c) & 1) && Bvh4Node::is_leaf(node.child[c]) &&
                node.child[c] != Bvh4Node::kEmpty) {
                leaves |= 1 << c;
            }
        }
        // Leaves: each ray by its own box test, then its own search.
        if (leaves != 0) {
            for (int i = 0; i < count; ++i) {
                __m128 ray_tnear;
                int own = hit_children(node, box_rays[i], _mm_set1_ps(float_up(search[i]->tmax)),
                                       ray_tnear) &
                          leaves;
                for (; own != 0; own &= own - 1) {
                    const std::uint32_t leaf =
                        node.child[__builtin_ctz(static_cast<unsigned>(own))];
                    search[i]->visit_leaf(Bvh4Node::leaf_first(leaf), Bvh4Node::leaf_count(leaf));
                }
            }
            tmax_f = packet_tmax();
        }
        // Inner nodes wait on the stack, nearest on top.
        for (int k = 0; k < n; ++k) {
            if (!Bvh4Node::is_leaf(h[k].child)) stack[top++] = h[k];
        }
    }
    return true;
}

}  // namespace tessera::detail
