#include "world/bvh.h"

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <bit>
#include <exception>
#include <limits>
#include <thread>

#include "world/float_bounds.h"

namespace tessera::detail {
namespace {

constexpr int kBins = 16;
// Relative costs for the SAH: visiting a node, testing one item alone, and testing a block of
// up to four grouped items (triangles) at once, which costs about as much as one alone.
constexpr float kTraversalCost = 1.0f;
constexpr float kItemCost = 1.0f;

// Cost of testing `grouped` items four at a time and `single` ones one by one.
float items_cost(std::uint32_t grouped, std::uint32_t single) {
    return kItemCost * static_cast<float>((grouped + 3) / 4 + single);
}
// Past this depth, splits are at the median: it bounds the depth for any input, however
// lopsided the SAH's choices would be.
constexpr int kSahDepthLimit = 64;

// The first three lanes of a vector (the fourth of a record holds bits, not a coordinate).
inline __m128 xyz(__m128 v) {
    return _mm_and_ps(v, _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1)));
}
inline __m128 load_lo(const BvhItem& b) {
    return xyz(_mm_load_ps(b.lo));
}
inline __m128 load_hi(const BvhItem& b) {
    return xyz(_mm_load_ps(b.hi));
}
// Twice the centre of the box, the coordinates clamped to the finite floats first so that a
// box wider than float's range (+-inf) still has a centre, never NaN.
inline __m128 centroid2(const BvhItem& b) {
    const __m128 big = _mm_set1_ps(std::numeric_limits<float>::max());
    const __m128 lo = _mm_min_ps(_mm_max_ps(load_lo(b), _mm_sub_ps(_mm_setzero_ps(), big)), big);
    const __m128 hi = _mm_min_ps(_mm_max_ps(load_hi(b), _mm_sub_ps(_mm_setzero_ps(), big)), big);
    return _mm_add_ps(lo, hi);
}
inline float lane(__m128 v, int i) {
    alignas(16) float f[4];
    _mm_store_ps(f, v);
    return f[i];
}

// A box of float lanes; empty as lo = +inf, hi = -inf.
struct Box4 {
    __m128 lo = _mm_set1_ps(std::numeric_limits<float>::infinity());
    __m128 hi = _mm_set1_ps(-std::numeric_limits<float>::infinity());

    void extend(__m128 l, __m128 h) {
        lo = _mm_min_ps(lo, l);
        hi = _mm_max_ps(hi, h);
    }
    void extend(const Box4& b) { extend(b.lo, b.hi); }
    // Half the surface area, 0 for an empty box: x * y + y * z + z * x, in that order, in
    // registers (the sweeps of best_split run it for every bin of every node).
    float half_area() const {
        if (!(_mm_cvtss_f32(lo) <= _mm_cvtss_f32(hi))) return 0;
        const __m128 d = _mm_sub_ps(hi, lo);
        const __m128 p = _mm_mul_ps(d, _mm_shuffle_ps(d, d, _MM_SHUFFLE(3, 0, 2, 1)));
        const __m128 xy_yz = _mm_add_ss(p, _mm_shuffle_ps(p, p, _MM_SHUFFLE(3, 2, 1, 1)));
        return _mm_cvtss_f32(_mm_add_ss(xy_yz, _mm_shuffle_ps(p, p, _MM_SHUFFLE(3, 2, 1, 2))));
    }
    // Whether a coordinate of the box is zero, of either sign: the one case where the order
    // of the min/max that made it shows in its bits (minps keeps the later of -0 and +0).
    bool has_zero() const {
        const __m128 zero = _mm_setzero_ps();
        return (_mm_movemask_ps(_mm_or_ps(_mm_cmpeq_ps(lo, zero), _mm_cmpeq_ps(hi, zero))) & 7) !=
               0;
    }
};

struct Split {
    int axis = -1;
    int bin = 0;  // items in bins [0, bin] go left
    float cost = 0;
};

// The bin of each axis for a centroid (twice the centre), as four lanes: (c - lo) * scale,
// truncated, NaN (a zero extent's 0 * inf) to bin 0 and everything past the last bin into it.
// Clamped before the conversion: a subnormal extent makes `scale` infinite, and then the
// product is NaN or beyond int's range, which the conversion may not be given (found by
// fuzz/obj_fuzzer; input kept in tests/fuzz/crashes/obj/, replayed by fuzz_replay_obj).
struct Binner {
    __m128 lo, scale;

    Binner(const Box4& centroids) {
        lo = centroids.lo;
        scale = _mm_div_ps(_mm_set1_ps(static_cast<float>(kBins)), _mm_sub_ps(centroids.hi, lo));
    }
    __m128i bins(__m128 c) const {
        const __m128 t = _mm_mul_ps(_mm_sub_ps(c, lo), scale);
        // maxps returns its second operand when the first is NaN.
        const __m128 clamped =
            _mm_min_ps(_mm_max_ps(t, _mm_setzero_ps()), _mm_set1_ps(static_cast<float>(kBins - 1)));
        return _mm_cvttps_epi32(clamped);
    }
};

// A node's items' bounds and the bounds of their centroids (twice the centres).
struct Bounds {
    Box4 boxes, centroids;

    void add(const BvhItem& b) {
        const __m128 c = centroid2(b);
        boxes.extend(load_lo(b), load_hi(b));
        centroids.extend(c, c);
    }
    // The bounds of [begin, end) taken in order, as the build took them before it carried
    // them from parent to child: the same bits even where a coordinate is -0 or +0.
    static Bounds of(const BvhItem* begin, const BvhItem* end) {
        Bounds r;
        for (const BvhItem* b = begin; b != end; ++b)
            r.add(*b);
        return r;
    }
};

struct BuildOutput {
    LargeVector<BvhNode> nodes;
    int depth = 0;
};

struct Range {
    std::uint32_t node;    // index of the node to fill
    std::uint32_t parent;  // the node whose `index` names this one when it is a second child
    std::uint32_t begin, end;
    int depth;
    bool second_child;
    // The items' bounds, found by the parent's partition (a pass of its own saved per node).
    Bounds bounds;
};

// The two children of a split node: where the items split, and each side's bounds.
struct Children {
    std::uint32_t mid = 0;  // 0: the node is a leaf
    Bounds first, second;
};

class Builder {
  public:
    explicit Builder(LargeVector<BvhItem> items) : items_(std::move(items)) {}

    // The tree is the same whatever the thread count: a node's two children are built at
    // once, each over its own part of the items, and laid out as the one-thread build lays
    // them out (depth first, the first child right after its parent).
    BuildOutput run(unsigned threads, LargeVector<std::uint32_t>& order) {
        BuildOutput r;
        if (!items_.empty()) {
            r = build_range({0, 0, 0, static_cast<std::uint32_t>(items_.size()), 1, false,
                             Bounds::of(items_.data(), items_.data() + items_.size())},
                            threads);
        }
        order.resize(items_.size());
        for (std::size_t i = 0; i < items_.size(); ++i)
            order[i] = items_[i].id;
        return r;
    }

  private:
    // Ranges smaller than this are built on one thread.
    static constexpr std::uint32_t kParallelItems = 1u << 14;

    // The subtree over `range`, its root at 0 of the nodes returned, on up to `threads`.
    BuildOutput build_range(const Range& range, unsigned threads) {
        BuildOutput r;
        if (threads < 2 || range.end - range.begin < kParallelItems) {
            build_subtree(range, r);
            return r;
        }
        BvhNode node;
        const Children kids = split_node(range, node);
        const std::uint32_t mid = kids.mid;
        r.nodes.push_back(node);
        r.depth = range.depth;
        if (mid == 0) return r;  // a leaf
        BuildOutput first;
        std::exception_ptr failed;
        std::thread other([&] {
            try {
                first = build_range({0, 0, range.begin, mid, range.depth + 1, false, kids.first},
                                    threads / 2);
            } catch (...) {
                failed = std::current_exception();
            }
        });
        BuildOutput second;
        try {
            second = build_range({0, 0, mid, range.end, range.depth + 1, false, kids.second},
                                 threads - threads / 2);
        } catch (...) {
            other.join();
            throw;
        }
        other.join();
        if (failed) std::rethrow_exception(failed);
        r.nodes.reserve(1 + first.nodes.size() + second.nodes.size());
        append(first, r);
        r.nodes[0].index = static_cast<std::uint32_t>(r.nodes.size());
        append(second, r);
        r.depth = std::max(first.depth, second.depth);
        return r;
    }

    // Copies a subtree's nodes to the end of r's, its second-child indices moved with them.
    static void append(const BuildOutput& sub, BuildOutput& r) {
        const auto offset = static_cast<std::uint32_t>(r.nodes.size());
        for (BvhNode node : sub.nodes) {
            if (node.count == 0) node.index += offset;
            r.nodes.push_back(node);
        }
    }

    // One subtree in the order of the one-thread build, its root at 0 of `r.nodes`.
    void build_subtree(Range root, BuildOutput& r) {
        std::vector<Range> todo;
        root.node = 0;
        root.second_child = false;
        todo.push_back(root);
        // At most 2n - 1 nodes: reserved once (only the pages used are ever touched), so
        // that the nodes are never copied as they grow.
        r.nodes.reserve(2 * static_cast<std::size_t>(root.end - root.begin) - 1);
        r.nodes.emplace_back();
        while (!todo.empty()) {
            Range range = todo.back();
            todo.pop_back();
            if (range.second_child) {
                range.node = static_cast<std::uint32_t>(r.nodes.size());
                r.nodes.emplace_back();
                r.nodes[range.parent].index = range.node;
            }
            r.depth = std::max(r.depth, range.depth);
            const Children kids = split_node(range, r.nodes[range.node]);
            const std::uint32_t mid = kids.mid;
            if (mid == 0) continue;
            // The first child is built next, at node + 1; the second once the first is done.
            todo.push_back({0, range.node, mid, range.end, range.depth + 1, true, kids.second});
            todo.push_back({static_cast<std::uint32_t>(r.nodes.size()), range.node, range.begin,
                            mid, range.depth + 1, false, kids.first});
            r.nodes.emplace_back();
        }
    }

    // Fills `node` for the items of `range`: its bounds, and for a leaf its items. Returns
    // where the items split for an inner node (they are partitioned there), 0 for a leaf,
    // and the bounds of both sides.
    Children split_node(const Range& range, BvhNode& node) {
        BvhItem* const begin = items_.data() + range.begin;
        BvhItem* const end = items_.data() + range.end;
        // Carried bounds have the values of the in-order pass; only a zero's sign can differ.
        const Bounds given = range.bounds.boxes.has_zero() ? Bounds::of(begin, end) : range.bounds;
        const Box4& bounds = given.boxes;
        const Box4& centroids = given.centroids;
        alignas(16) float lo[4], hi[4], clo[4], chi[4];
        _mm_store_ps(lo, bounds.lo);
        _mm_store_ps(hi, bounds.hi);
        _mm_store_ps(clo, centroids.lo);
        _mm_store_ps(chi, centroids.hi);
        for (int a = 0; a < 3; ++a) {
            node.lo[a] = lo[a];
            node.hi[a] = hi[a];
        }
        const std::uint32_t n = range.end - range.begin;
        Children kids;
        const auto make_leaf = [&]() -> Children {
            node.index = range.begin;
            node.count = static_cast<std::uint16_t>(n);
            return {};
        };
        if (n == 1) return make_leaf();
        if (n <= Bvh::kMaxLeaf) {
            // A split costs at least kTraversalCost (1 plus areas that are never negative;
            // NaN costs are never chosen), so a leaf that costs no more than that is what the
            // SAH would choose: no need to bin it. Most leaves are such.
            std::uint32_t g = 0;
            for (const BvhItem* b = begin; b != end; ++b)
                g += b->grouped != 0;
            if (items_cost(g, n - g) <= kTraversalCost) return make_leaf();
        }

        int axis = 0;
        for (int a = 1; a < 3; ++a) {
            if (chi[a] - clo[a] > chi[axis] - clo[axis]) axis = a;
        }
        BvhItem* mid = begin;
        if (chi[axis] - clo[axis] > 0 && range.depth < kSahDepthLimit) {
            const Binner binner(centroids);
            std::uint32_t grouped = 0;
            const Split split = best_split(begin, end, binner, bounds, clo, chi, grouped);
            const float leaf_cost = items_cost(grouped, n - grouped);
            if (split.axis < 0 || (n <= Bvh::kMaxLeaf && leaf_cost <= split.cost)) {
                if (n <= Bvh::kMaxLeaf) return make_leaf();
            }
            if (split.axis >= 0) {
                axis = split.axis;
                mid = partition(begin, end, binner, axis, split.bin, kids);
            }
        } else if (n <= Bvh::kMaxLeaf) {
            return make_leaf();
        }
        if (mid == begin || mid == end) {
            // All centroids in one place (or the SAH found nothing): split at the median.
            mid = begin + n / 2;
            std::nth_element(begin, mid, end, [&](const BvhItem& a, const BvhItem& b) {
                const float ca = lane(centroid2(a), axis), cb = lane(centroid2(b), axis);
                return ca < cb || (ca == cb && a.id < b.id);
            });
            kids.first = Bounds::of(begin, mid);
            kids.second = Bounds::of(mid, end);
        }
        node.count = 0;
        kids.mid = static_cast<std::uint32_t>(mid - items_.data());
        return kids;
    }

    // std::partition of [first, last) by "bin on `axis` at most `split_bin`", step for step
    // as libstdc++ does it (the bidirectional loop, which tests each item exactly once), so
    // the items end in the same order; each side's bounds are gathered as the items are
    // tested.
    static BvhItem* partition(BvhItem* first, BvhItem* last, const Binner& binner, int axis,
                              int split_bin, Children& kids) {
        const __m128i limit = _mm_set1_epi32(split_bin);
        const int axis_bit = 1 << axis;
        Box4 left_box, left_c, right_box, right_c;
        const auto goes_left = [&](const BvhItem& b) {
            const __m128 l = load_lo(b), h = load_hi(b);
            const __m128 c = centroid2(b);
            const bool left =
                (_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(binner.bins(c), limit))) &
                 axis_bit) == 0;
            if (left) {
                left_box.extend(l, h);
                left_c.extend(c, c);
            } else {
                right_box.extend(l, h);
                right_c.extend(c, c);
            }
            return left;
        };
        BvhItem* mid = nullptr;
        for (;;) {
            for (;;) {
                if (first == last) {
                    mid = first;
                    break;
                }
                if (goes_left(*first)) {
                    ++first;
                } else {
                    break;
                }
            }
            if (mid) break;
            --last;
            for (;;) {
                if (first == last) {
                    mid = first;
                    break;
                }
                if (!goes_left(*last)) {
                    --last;
                } else {
                    break;
                }
            }
            if (mid) break;
            std::iter_swap(first, last);
            ++first;
        }
        kids.first = {left_box, left_c};
        kids.second = {right_box, right_c};
        return mid;
    }

    // The bins of one axis: each bin's box and its items, counted as 1 + 2^32 per grouped one
    // (the grouped count is the upper half). Only the bins in `used` hold anything: a bin is
    // set by its first item, so a node's binning starts without clearing 16 bins per axis
    // (most nodes are small, and clearing was much of their cost).
    struct AxisBins {
        __m128 lo[kBins], hi[kBins];
        std::uint64_t count[kBins];
        std::uint32_t used = 0;

        void add(int bin, __m128 l, __m128 h, std::uint64_t n) {
            const std::uint32_t bit = 1u << bin;
            if (used & bit) {
                lo[bin] = _mm_min_ps(lo[bin], l);
                hi[bin] = _mm_max_ps(hi[bin], h);
                count[bin] += n;
            } else {
                // min(+inf, l) and max(-inf, h): the first item's box itself.
                lo[bin] = l;
                hi[bin] = h;
                count[bin] = n;
                used |= bit;
            }
        }
        void add(const AxisBins& other) {
            for (std::uint32_t m = other.used; m != 0; m &= m - 1) {
                const int bin = std::countr_zero(m);
                add(bin, other.lo[bin], other.hi[bin], other.count[bin]);
            }
        }
    };
    static void bin_item(const BvhItem& b, const Binner& binner, AxisBins* bins) {
        const __m128 lo = load_lo(b), hi = load_hi(b);
        const __m128i bin = binner.bins(centroid2(b));
        const std::uint64_t one = 1 + (static_cast<std::uint64_t>(b.grouped != 0) << 32);
        bins[0].add(_mm_cvtsi128_si32(bin), lo, hi, one);
        bins[1].add(_mm_cvtsi128_si32(_mm_shuffle_epi32(bin, 1)), lo, hi, one);
        bins[2].add(_mm_cvtsi128_si32(_mm_shuffle_epi32(bin, 2)), lo, hi, one);
    }
    // The same into bins all set up front (empty boxes, zero counts), without the tests.
    static void bin_item_cleared(const BvhItem& b, const Binner& binner, AxisBins* bins) {
        const __m128 lo = load_lo(b), hi = load_hi(b);
        const __m128i bin = binner.bins(centroid2(b));
        const std::uint64_t one = 1 + (static_cast<std::uint64_t>(b.grouped != 0) << 32);
        const int i[3] = {_mm_cvtsi128_si32(bin), _mm_cvtsi128_si32(_mm_shuffle_epi32(bin, 1)),
                          _mm_cvtsi128_si32(_mm_shuffle_epi32(bin, 2))};
        for (int a = 0; a < 3; ++a) {
            bins[a].lo[i[a]] = _mm_min_ps(bins[a].lo[i[a]], lo);
            bins[a].hi[i[a]] = _mm_max_ps(bins[a].hi[i[a]], hi);
            bins[a].count[i[a]] += one;
        }
    }
    static void clear(AxisBins* bins) {
        for (int a = 0; a < 3; ++a) {
            for (int i = 0; i < kBins; ++i) {
                bins[a].lo[i] = _mm_set1_ps(std::numeric_limits<float>::infinity());
                bins[a].hi[i] = _mm_set1_ps(-std::numeric_limits<float>::infinity());
                bins[a].count[i] = 0;
            }
        }
    }
#if defined(__GNUC__) && defined(__x86_64__)
    __attribute__((target("avx"))) static void add_avx(const BvhItem& item, const Binner& binner,
                                                       __m256 negate_hi, float (*box)[kBins][8],
                                                       std::uint64_t (*count)[kBins]) {
        const __m256 v = _mm256_xor_ps(_mm256_load_ps(item.lo), negate_hi);
        const __m128i bin = binner.bins(centroid2(item));
        const std::uint64_t one = 1 + (static_cast<std::uint64_t>(item.grouped != 0) << 32);
        const int i[3] = {_mm_cvtsi128_si32(bin), _mm_cvtsi128_si32(_mm_shuffle_epi32(bin, 1)),
                          _mm_cvtsi128_si32(_mm_shuffle_epi32(bin, 2))};
        for (int a = 0; a < 3; ++a) {
            float* const f = box[a][i[a]];
            _mm256_store_ps(f, _mm256_min_ps(_mm256_load_ps(f), v));
            count[a][i[a]] += one;
        }
    }
    // bin_item_cleared over [b, end), alternating between `even` and `odd`, in 256-bit
    // registers where the processor has them (AVX): a bin's box as one vector of its lows
    // and its negated highs, so one min takes both (max(h, x) is -min(-h, -x), the same
    // float, chosen by the same comparison).
    __attribute__((target("avx"))) static void bin_items_avx(const BvhItem* b, const BvhItem* end,
                                                             const Binner& binner, AxisBins* even,
                                                             AxisBins* odd) {
        alignas(32) float box[2][3][kBins][8];
        std::uint64_t count[2][3][kBins] = {};
        const __m256 empty = _mm256_set1_ps(std::numeric_limits<float>::infinity());
        for (int s = 0; s < 2; ++s) {
            for (int a = 0; a < 3; ++a) {
                for (int i = 0; i < kBins; ++i)
                    _mm256_store_ps(box[s][a][i], empty);
            }
        }
        const __m256 negate_hi = _mm256_castsi256_ps(_mm256_set_epi32(
            0, INT32_MIN, INT32_MIN, INT32_MIN, 0, 0, 0, 0));  // lanes 4..6: the highs
        for (; end - b >= 2; b += 2) {
            add_avx(b[0], binner, negate_hi, box[0], count[0]);
            add_avx(b[1], binner, negate_hi, box[1], count[1]);
        }
        if (b != end) add_avx(*b, binner, negate_hi, box[0], count[0]);
        const __m128 sign = _mm_set1_ps(-0.0f);
        for (int s = 0; s < 2; ++s) {
            AxisBins* const bins = s == 0 ? even : odd;
            for (int a = 0; a < 3; ++a) {
                for (int i = 0; i < kBins; ++i) {
                    // xyz(): the fourth lanes held the id and grouped bits.
                    bins[a].lo[i] = xyz(_mm_load_ps(box[s][a][i]));
                    bins[a].hi[i] = xyz(_mm_xor_ps(_mm_load_ps(box[s][a][i] + 4), sign));
                    bins[a].count[i] = count[s][a][i];
                }
            }
        }
        _mm256_zeroupper();
    }
    static bool has_avx() {
        static const bool avx = __builtin_cpu_supports("avx");
        return avx;
    }
#else
    static bool has_avx() {
        return false;
    }
    static void bin_items_avx(const BvhItem*, const BvhItem*, const Binner&, AxisBins*, AxisBins*) {
    }
#endif

    // Marks the bins that hold items as used.
    static void mark_used(AxisBins* bins) {
        for (int a = 0; a < 3; ++a) {
            bins[a].used = 0;
            for (int i = 0; i < kBins; ++i)
                bins[a].used |= static_cast<std::uint32_t>(bins[a].count[i] != 0) << i;
        }
    }

    // Items from this many on alternate between two sets of bins, merged after: neighbours
    // often share a bin, and one set would make each wait on the store of the one before.
    static constexpr std::ptrdiff_t kTwoBinSets = 128;

    // The best split of the items over the bins of every axis whose centroids spread, all
    // binned in one pass; `grouped` gets the number of grouped items. Min, max and counts do
    // not depend on the order the items are binned in (nor do the areas made of them, whatever
    // the sign of a zero). Only the bins that hold items are swept: between two of them the
    // split moves nothing, so its cost is the same, and the lower bin is the one chosen.
    static Split best_split(const BvhItem* begin, const BvhItem* end, const Binner& binner,
                            const Box4& bounds, const float* clo, const float* chi,
                            std::uint32_t& grouped) {
        AxisBins bins[3];
        const BvhItem* b = begin;
        if (end - begin >= kTwoBinSets && has_avx()) {
            AxisBins odd[3];
            bin_items_avx(begin, end, binner, bins, odd);
            mark_used(bins);
            mark_used(odd);
            for (int a = 0; a < 3; ++a)
                bins[a].add(odd[a]);
        } else if (end - begin >= kTwoBinSets) {
            AxisBins odd[3];
            clear(bins);
            clear(odd);
            for (; end - b >= 2; b += 2) {
                bin_item_cleared(b[0], binner, bins);
                bin_item_cleared(b[1], binner, odd);
            }
            if (b != end) bin_item_cleared(*b, binner, bins);
            mark_used(bins);
            mark_used(odd);
            for (int a = 0; a < 3; ++a)
                bins[a].add(odd[a]);
        } else {
            for (; b != end; ++b)
                bin_item(*b, binner, bins);
        }
        std::uint64_t all = 0;
        for (std::uint32_t m = bins[0].used; m != 0; m &= m - 1)
            all += bins[0].count[std::countr_zero(m)];
        grouped = static_cast<std::uint32_t>(all >> 32);
        Split best;
        best.cost = std::numeric_limits<float>::infinity();
        const float parent_area = bounds.half_area();
        for (int axis = 0; axis < 3; ++axis) {
            if (!(chi[axis] - clo[axis] > 0)) continue;
            const AxisBins& ab = bins[axis];
            int used[kBins];
            int n = 0;
            for (std::uint32_t m = ab.used; m != 0; m &= m - 1)
                used[n++] = std::countr_zero(m);
            // Sweep from the right for the areas and costs of every right side.
            std::array<float, kBins> right_area, right_cost;
            Box4 acc;
            std::uint64_t count = 0;
            for (int j = n - 1; j > 0; --j) {
                acc.extend(ab.lo[used[j]], ab.hi[used[j]]);
                count += ab.count[used[j]];
                const auto g = static_cast<std::uint32_t>(count >> 32);
                right_area[j] = acc.half_area();
                right_cost[j] = items_cost(g, static_cast<std::uint32_t>(count) - g);
            }
            acc = Box4{};
            count = 0;
            for (int j = 0; j < n - 1; ++j) {
                acc.extend(ab.lo[used[j]], ab.hi[used[j]]);
                count += ab.count[used[j]];
                const auto g = static_cast<std::uint32_t>(count >> 32);
                const float cost =
                    kTraversalCost +
                    (acc.half_area() * items_cost(g, static_cast<std::uint32_t>(count) - g) +
                     right_area[j + 1] * right_cost[j + 1]) /
                        parent_area;
                if (cost < best.cost) best = {axis, used[j], cost};
            }
        }
        return best;
    }

    LargeVector<BvhItem> items_;
};

}  // namespace

BvhItem::BvhItem(const Aabb& box, std::uint32_t index, bool is_grouped)
    : id(index), grouped(is_grouped) {
    for (int a = 0; a < 3; ++a) {
        lo[a] = float_down(box.lo[a]);
        hi[a] = float_up(box.hi[a]);
    }
}

Bvh Bvh::build(std::span<const Aabb> boxes, const std::vector<bool>& grouped, unsigned threads) {
    LargeVector<BvhItem> items(boxes.size());
    for (std::size_t i = 0; i < boxes.size(); ++i)
        items[i] = BvhItem(boxes[i], static_cast<std::uint32_t>(i), !grouped.empty() && grouped[i]);
    return build(std::move(items), threads);
}

Bvh Bvh::build(LargeVector<BvhItem> items, unsigned threads) {
    // Twice the hardware's threads by default: the SAH splits unevenly, and with more subtrees
    // than cores no core waits for a larger one.
    if (threads == 0) threads = 2 * std::max(1u, std::thread::hardware_concurrency());
    Bvh bvh;
    BuildOutput r = Builder(std::move(items)).run(threads, bvh.order_);
    bvh.nodes_ = std::move(r.nodes);
    bvh.depth_ = r.depth;
    return bvh;
}

}  // namespace tessera::detail
