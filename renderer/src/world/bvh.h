// The binary bounding volume hierarchy built by the binned surface area heuristic; the tracer
// traverses its 4-wide form (bvh4.h).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "world/aabb.h"
#include "world/large_allocator.h"

namespace tessera::detail {

// A node's box is in single precision, rounded outward from the items' double boxes (as the
// 4-wide nodes hold it): 32 bytes a node.
struct BvhNode {
    float lo[3], hi[3];
    std::uint32_t index =
        0;  // inner: the second child (the first is the next node); leaf: first item
    std::uint16_t count = 0;  // 0 for an inner node, else the number of items in the leaf

    Aabb bounds() const { return {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}}; }
};
static_assert(sizeof(BvhNode) == 32);

// An item as the build takes it and moves it: its box in single precision, rounded outward
// (so every bound made of these boxes holds the double ones), its index, and whether it is
// grouped, in the fourth lanes of two SSE vectors. The build partitions these records
// themselves, not indices into them, so each pass over a range reads it in order.
struct alignas(32) BvhItem {
    float lo[3];
    std::uint32_t id;
    float hi[3];
    std::uint32_t grouped;

    BvhItem() = default;
    BvhItem(const Aabb& box, std::uint32_t index, bool is_grouped);
};
static_assert(sizeof(BvhItem) == 32);

class Bvh {
  public:
    // Leaves hold at most this many items.
    static constexpr int kMaxLeaf = 8;
    // The build keeps every tree shallower than this, whatever the input.
    static constexpr int kDepthBound = 128;

    // Builds over the items' boxes. Item i of the leaves is boxes[order()[i]]. Items marked
    // in `grouped` (none if it is empty) are tested four at a time, which the surface area
    // heuristic takes into account. Subtrees are built on up to `threads` threads, the calling
    // one included (0: twice the hardware's); the tree is the same for any count.
    static Bvh build(std::span<const Aabb> boxes, const std::vector<bool>& grouped = {},
                     unsigned threads = 0);
    // The same over items made already (item i with id i), taken over by the build.
    static Bvh build(LargeVector<BvhItem> items, unsigned threads = 0);

    const LargeVector<BvhNode>& nodes() const { return nodes_; }
    const LargeVector<std::uint32_t>& order() const { return order_; }
    int depth() const { return depth_; }

  private:
    LargeVector<BvhNode> nodes_;
    LargeVector<std::uint32_t> order_;
    int depth_ = 0;
};

}  // namespace tessera::detail
