#include "bvh.h"

#include <algorithm>
#include <array>
#include <exception>
#include <limits>
#include <numeric>
#include <thread>

namespace tessera::detail {
namespace {

constexpr int kBins = 16;
// Relative costs for the SAH: visiting a node, testing one item alone, and testing a block of
// up to four grouped items (triangles) at once, which costs about as much as one alone.
constexpr double kTraversalCost = 1.0;
constexpr double kItemCost = 1.0;

// Cost of testing `grouped` items four at a time and `single` ones one by one.
double items_cost(std::uint32_t grouped, std::uint32_t single) {
    return kItemCost * ((grouped + 3) / 4 + single);
}
// Past this depth, splits are at the median: it bounds the depth for any input, however
// lopsided the SAH's choices would be.
constexpr int kSahDepthLimit = 64;

struct Split {
    int axis = -1;
    int bin = 0;  // items in bins [0, bin] go left
    double cost = 0;
};

struct BuildOutput {
    std::vector<BvhNode> nodes;
    std::vector<std::uint32_t> order;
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
    Builder(const std::vector<Aabb>& boxes, const std::vector<bool>& grouped)
        : boxes_(boxes), grouped_(grouped), centroids_(boxes.size()) {
        for (std::size_t i = 0; i < boxes.size(); ++i)
            centroids_[i] = boxes[i].centroid();
    }

    // The tree is the same whatever the thread count: a node's two children are built at
    // once, each over its own part of `order`, and laid out as the one-thread build lays
    // them out (depth first, the first child right after its parent).
    BuildOutput run(unsigned threads) {
        BuildOutput r;
        r.order.resize(boxes_.size());
        std::iota(r.order.begin(), r.order.end(), 0u);
        if (boxes_.empty()) return r;
        BuildOutput tree =
            build_range(r.order.data(),
                        {0, 0, 0, static_cast<std::uint32_t>(boxes_.size()), 1, false}, threads);
        r.nodes = std::move(tree.nodes);
        r.depth = tree.depth;
        return r;
    }

  private:
    // Ranges smaller than this are built on one thread.
    static constexpr std::uint32_t kParallelItems = 1u << 14;

    // The subtree over `range`, its root at 0 of the nodes returned, on up to `threads`.
    BuildOutput build_range(std::uint32_t* items, const Range& range, unsigned threads) const {
        BuildOutput r;
        if (threads < 2 || range.end - range.begin < kParallelItems) {
            build_subtree(items, range, r);
            return r;
        }
        BvhNode node;
        const std::uint32_t mid = split_node(items, range, node);
        r.nodes.push_back(node);
        r.depth = range.depth;
        if (mid == 0) return r;  // a leaf
        BuildOutput first;
        std::exception_ptr failed;
        std::thread other([&] {
            try {
                first = build_range(items, {0, 0, range.begin, mid, range.depth + 1, false},
                                    threads / 2);
            } catch (...) {
                failed = std::current_exception();
            }
        });
        BuildOutput second;
        try {
            second = build_range(items, {0, 0, mid, range.end, range.depth + 1, false},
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
    void build_subtree(std::uint32_t* items, Range root, BuildOutput& r) const {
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
            const std::uint32_t mid = split_node(items, range, r.nodes[range.node]);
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
    std::uint32_t split_node(std::uint32_t* items, const Range& range, BvhNode& node) const {
        Aabb bounds, centroid_bounds;
        for (std::uint32_t i = range.begin; i < range.end; ++i) {
            bounds.extend(boxes_[items[i]]);
            centroid_bounds.extend(centroids_[items[i]]);
        }
        node.bounds = bounds;
        const std::uint32_t n = range.end - range.begin;
        const auto make_leaf = [&]() -> std::uint32_t {
            node.index = range.begin;
            node.count = static_cast<std::uint16_t>(n);
            return 0;
        };
        if (n == 1) return make_leaf();

        std::uint32_t mid = 0;
        int axis = max_dimension(centroid_bounds.diagonal());
        const double extent = centroid_bounds.diagonal()[axis];
        if (extent > 0 && range.depth < kSahDepthLimit) {
            const Split split = best_split(items, range, bounds, centroid_bounds);
            std::uint32_t grouped = 0;
            for (std::uint32_t i = range.begin; i < range.end; ++i)
                grouped += is_grouped(items[i]);
            const double leaf_cost = items_cost(grouped, n - grouped);
            if (split.axis < 0 || (n <= Bvh::kMaxLeaf && leaf_cost <= split.cost)) {
                if (n <= Bvh::kMaxLeaf) return make_leaf();
            }
            if (split.axis >= 0) {
                axis = split.axis;
                const double lo = centroid_bounds.lo[axis];
                const double scale = kBins / centroid_bounds.diagonal()[axis];
                std::uint32_t* m =
                    std::partition(items + range.begin, items + range.end, [&](std::uint32_t item) {
                        return bin_of(centroids_[item][axis], lo, scale) <= split.bin;
                    });
                mid = static_cast<std::uint32_t>(m - items);
            }
        } else if (n <= Bvh::kMaxLeaf) {
            return make_leaf();
        }
        if (mid <= range.begin || mid >= range.end) {
            // All centroids in one place (or the SAH found nothing): split at the median.
            mid = range.begin + n / 2;
            std::nth_element(items + range.begin, items + mid, items + range.end,
                             [&](std::uint32_t a, std::uint32_t b) {
                                 return centroids_[a][axis] < centroids_[b][axis] ||
                                        (centroids_[a][axis] == centroids_[b][axis] && a < b);
                             });
        }
        node.count = 0;
        return mid;
    }

    static int bin_of(double c, double lo, double scale) {
        // Clamped before the conversion: a subnormal extent makes `scale` infinite, and then
        // (c - lo) * scale is NaN for the lowest centroid (0 * inf) or beyond int's range,
        // which static_cast<int> may not be given (found by fuzz/obj_fuzzer; input kept in
        // tests/fuzz/crashes/obj/). NaN goes to bin 0, where c == lo belongs.
        const double t = (c - lo) * scale;
        if (!(t > 0)) return 0;
        if (t >= kBins - 1) return kBins - 1;
        return static_cast<int>(t);
    }

    Split best_split(const std::uint32_t* items, const Range& range, const Aabb& bounds,
                     const Aabb& centroid_bounds) const {
        Split best;
        best.cost = std::numeric_limits<double>::infinity();
        const double parent_area = bounds.half_area();
        for (int axis = 0; axis < 3; ++axis) {
            const double extent = centroid_bounds.diagonal()[axis];
            if (!(extent > 0)) continue;
            const double lo = centroid_bounds.lo[axis];
            const double scale = kBins / extent;
            std::array<Aabb, kBins> bin_box;
            std::array<std::uint32_t, kBins> bin_grouped{}, bin_single{};
            for (std::uint32_t i = range.begin; i < range.end; ++i) {
                const int b = bin_of(centroids_[items[i]][axis], lo, scale);
                bin_box[b].extend(boxes_[items[i]]);
                ++(is_grouped(items[i]) ? bin_grouped : bin_single)[b];
            }
            // Sweep from the right for the areas and costs of every right side.
            std::array<double, kBins> right_area{}, right_cost{};
            Aabb acc;
            std::uint32_t grouped = 0, single = 0;
            for (int b = kBins - 1; b > 0; --b) {
                acc.extend(bin_box[b]);
                grouped += bin_grouped[b];
                single += bin_single[b];
                right_area[b] = acc.half_area();
                right_cost[b] = grouped + single == 0 ? -1 : items_cost(grouped, single);
            }
            acc = Aabb{};
            grouped = single = 0;
            for (int b = 0; b < kBins - 1; ++b) {
                acc.extend(bin_box[b]);
                grouped += bin_grouped[b];
                single += bin_single[b];
                if (grouped + single == 0 || right_cost[b + 1] < 0) continue;
                const double cost =
                    kTraversalCost + (acc.half_area() * items_cost(grouped, single) +
                                      right_area[b + 1] * right_cost[b + 1]) /
                                         parent_area;
                if (cost < best.cost) best = {axis, b, cost};
            }
        }
        return best;
    }

    bool is_grouped(std::uint32_t item) const { return !grouped_.empty() && grouped_[item]; }

    const std::vector<Aabb>& boxes_;
    const std::vector<bool>& grouped_;
    std::vector<Vec3> centroids_;
};

}  // namespace

Bvh Bvh::build(const std::vector<Aabb>& boxes, const std::vector<bool>& grouped, unsigned threads) {
    // Twice the hardware's threads by default: the SAH splits unevenly, and with more subtrees
    // than cores no core waits for a larger one.
    if (threads == 0) threads = 2 * std::max(1u, std::thread::hardware_concurrency());
    BuildOutput r = Builder(boxes, grouped).run(threads);
    Bvh bvh;
    bvh.nodes_ = std::move(r.nodes);
    bvh.order_ = std::move(r.order);
    bvh.depth_ = r.depth;
    return bvh;
}

}  // namespace tessera::detail
