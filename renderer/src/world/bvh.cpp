#include "world/bvh.h"

#include <immintrin.h>

#include <algorithm>
#include <array>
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
    // Half the surface area, 0 for an empty box.
    float half_area() const {
        if (!(lane(lo, 0) <= lane(hi, 0))) return 0;
        const __m128 d = _mm_sub_ps(hi, lo);
        const float x = lane(d, 0), y = lane(d, 1), z = lane(d, 2);
        return x * y + y * z + z * x;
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
    int bin(__m128 c, int axis) const {
        alignas(16) std::int32_t b[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(b), bins(c));
        return b[axis];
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
            r = build_range({0, 0, 0, static_cast<std::uint32_t>(items_.size()), 1, false},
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
        const std::uint32_t mid = split_node(range, node);
        r.nodes.push_back(node);
        r.depth = range.depth;
        if (mid == 0) return r;  // a leaf
        BuildOutput first;
        std::exception_ptr failed;
        std::thread other([&] {
            try {
                first = build_range({0, 0, range.begin, mid, range.depth + 1, false}, threads / 2);
            } catch (...) {
                failed = std::current_exception();
            }
        });
        BuildOutput second;
        try {
            second =
                build_range({0, 0, mid, range.end, range.depth + 1, false}, threads - threads / 2);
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
            const std::uint32_t mid = split_node(range, r.nodes[range.node]);
            if (mid == 0) continue;
            // The first child is built next, at node + 1; the second once the first is done.
            todo.push_back({0, range.node, mid, range.end, range.depth + 1, true});
            todo.push_back({static_cast<std::uint32_t>(r.nodes.size()), range.node, range.begin,
                            mid, range.depth + 1, false});
            r.nodes.emplace_back();
        }
    }

    // Fills `node` for the items of `range`: its bounds, and for a leaf its items. Returns
    // where the items split for an inner node (they are partitioned there), 0 for a leaf.
    std::uint32_t split_node(const Range& range, BvhNode& node) {
        BvhItem* const begin = items_.data() + range.begin;
        BvhItem* const end = items_.data() + range.end;
        Box4 bounds, centroids;
        for (const BvhItem* b = begin; b != end; ++b) {
            bounds.extend(load_lo(*b), load_hi(*b));
            const __m128 c = centroid2(*b);
            centroids.extend(c, c);
        }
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
        const auto make_leaf = [&]() -> std::uint32_t {
            node.index = range.begin;
            node.count = static_cast<std::uint16_t>(n);
            return 0;
        };
        if (n == 1) return make_leaf();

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
                mid = std::partition(begin, end, [&](const BvhItem& b) {
                    return binner.bin(centroid2(b), axis) <= split.bin;
                });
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
        }
        node.count = 0;
        return static_cast<std::uint32_t>(mid - items_.data());
    }

    // The best split of the items over the bins of every axis whose centroids spread, all
    // binned in one pass; `grouped` gets the number of grouped items.
    static Split best_split(const BvhItem* begin, const BvhItem* end, const Binner& binner,
                            const Box4& bounds, const float* clo, const float* chi,
                            std::uint32_t& grouped) {
        std::array<std::array<Box4, kBins>, 3> bin_box;
        std::array<std::array<std::array<std::uint32_t, 2>, kBins>, 3> bin_count{};
        for (const BvhItem* b = begin; b != end; ++b) {
            const __m128 lo = load_lo(*b), hi = load_hi(*b);
            alignas(16) std::int32_t bin[4];
            _mm_store_si128(reinterpret_cast<__m128i*>(bin), binner.bins(centroid2(*b)));
            for (int a = 0; a < 3; ++a) {
                bin_box[a][bin[a]].extend(lo, hi);
                ++bin_count[a][bin[a]][b->grouped];
            }
        }
        grouped = 0;
        for (int i = 0; i < kBins; ++i)
            grouped += bin_count[0][i][1];
        Split best;
        best.cost = std::numeric_limits<float>::infinity();
        const float parent_area = bounds.half_area();
        for (int axis = 0; axis < 3; ++axis) {
            if (!(chi[axis] - clo[axis] > 0)) continue;
            // Sweep from the right for the areas and costs of every right side.
            std::array<float, kBins> right_area{}, right_cost{};
            Box4 acc;
            std::uint32_t g = 0, single = 0;
            for (int b = kBins - 1; b > 0; --b) {
                acc.extend(bin_box[axis][b]);
                g += bin_count[axis][b][1];
                single += bin_count[axis][b][0];
                right_area[b] = acc.half_area();
                right_cost[b] = g + single == 0 ? -1 : items_cost(g, single);
            }
            acc = Box4{};
            g = single = 0;
            for (int b = 0; b < kBins - 1; ++b) {
                acc.extend(bin_box[axis][b]);
                g += bin_count[axis][b][1];
                single += bin_count[axis][b][0];
                if (g + single == 0 || right_cost[b + 1] < 0) continue;
                const float cost = kTraversalCost + (acc.half_area() * items_cost(g, single) +
                                                     right_area[b + 1] * right_cost[b + 1]) /
                                                        parent_area;
                if (cost < best.cost) best = {axis, b, cost};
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
