// The binary bounding volume hierarchy built by the binned surface area heuristic; the tracer
// traverses its 4-wide form (bvh4.h).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "aabb.h"
#include "large_allocator.h"

namespace tessera::detail {

struct BvhNode {
    Aabb bounds;
    std::uint32_t index =
        0;  // inner: the second child (the first is the next node); leaf: first item
    std::uint16_t count = 0;  // 0 for an inner node, else the number of items in the leaf
};

class Bvh {
  public:
    // Leaves hold at most this many items.
    static constexpr int kMaxLeaf = 8;
    // The build keeps every tree shallower than this, whatever the input.
    static constexpr int kDepthBound = 128;

    // Builds over the items' boxes. Item i of the leaves is boxes[order()[i]]. Items marked
    // in `grouped` (none if it is empty) are tested four at a time, which the surface area
    // heuristic takes into account. Subtrees are built on up to `threads` threads (0: twice
    // the hardware's); the tree is the same for any count.
    static Bvh build(std::span<const Aabb> boxes, const std::vector<bool>& grouped = {},
                     unsigned threads = 0);

    const LargeVector<BvhNode>& nodes() const { return nodes_; }
    const LargeVector<std::uint32_t>& order() const { return order_; }
    int depth() const { return depth_; }

  private:
    LargeVector<BvhNode> nodes_;
    LargeVector<std::uint32_t> order_;
    int depth_ = 0;
};

}  // namespace tessera::detail
