// Bounding volume hierarchy: binned surface-area-heuristic build, flat depth-first node array,
// ordered stack traversal.
#pragma once

#include <cstdint>
#include <vector>

#include "aabb.h"
#include "float_bounds.h"
#include "ray.h"

namespace tessera::detail {

struct alignas(64) BvhNode {
    Aabb bounds;
    std::uint32_t index =
        0;  // inner: the second child (the first is the next node); leaf: first item
    std::uint16_t count = 0;  // 0 for an inner node, else the number of items in the leaf
    std::uint8_t axis = 0;    // inner: the split axis, to visit the nearer child first
};

class Bvh {
  public:
    // Leaves hold at most this many items.
    static constexpr int kMaxLeaf = 8;
    // Traversal stack depth; the build keeps trees shallower than this.
    static constexpr int kStackSize = 128;

    // Builds over the items' boxes. Item i of the leaves is boxes[order()[i]].
    static Bvh build(const std::vector<Aabb>& boxes);

    const std::vector<BvhNode>& nodes() const { return nodes_; }
    const std::vector<std::uint32_t>& order() const { return order_; }
    int depth() const { return depth_; }

    // Visits the leaves the ray may hit before `tmax`, nearer children first, calling
    // visit(first_item, item_count, tmax) for each; `visit` may shrink tmax (closest hit) and
    // returns true to stop the traversal (any hit).
    template <class Visit>
    void traverse(const TraversalRay& ray, double& tmax, Visit&& visit) const;

  private:
    std::vector<BvhNode> nodes_;
    std::vector<std::uint32_t> order_;
    int depth_ = 0;
};

// Slab test of a ray against a box, for t in [0, tmax]. The far distance is widened by the
// worst rounding of the test (Ize, "Robust BVH Ray Traversal", JCGT 2013), so a box is never
// missed by an ulp; a NaN from 0 * inf (an origin on a slab, a direction along it) is ignored.
inline bool hits_box(const Aabb& b, const TraversalRay& r, double tmax) {
    double t0 = 0, t1 = tmax;
    for (int i = 0; i < 3; ++i) {
        const double near = ((r.dir_negative[i] ? b.hi[i] : b.lo[i]) - r.origin[i]) * r.inv_dir[i];
        const double far = ((r.dir_negative[i] ? b.lo[i] : b.hi[i]) - r.origin[i]) * r.inv_dir[i];
        t0 = near > t0 ? near : t0;
        t1 = far < t1 ? far : t1;
    }
    return t0 <= t1 * (1 + 2 * gamma(3));
}

template <class Visit>
void Bvh::traverse(const TraversalRay& ray, double& tmax, Visit&& visit) const {
    if (nodes_.empty()) return;
    std::uint32_t stack[kStackSize];
    int top = 0;
    std::uint32_t current = 0;
    for (;;) {
        const BvhNode& node = nodes_[current];
        if (hits_box(node.bounds, ray, tmax)) {
            if (node.count == 0) {
                std::uint32_t first = current + 1, second = node.index;
                if (ray.dir_negative[node.axis]) std::swap(first, second);
                stack[top++] = second;
                current = first;
                continue;
            }
            if (visit(node.index, static_cast<std::uint32_t>(node.count), tmax)) return;
        }
        if (top == 0) return;
        current = stack[--top];
    }
}

}  // namespace tessera::detail
