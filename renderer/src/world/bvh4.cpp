#include "world/bvh4.h"

#include <algorithm>
#include <stdexcept>

namespace tessera::detail {
namespace {

class Collapser {
  public:
    Collapser(const Bvh& bvh,
              const std::function<Bvh4::ItemRange(std::uint32_t, std::uint32_t)>& emit)
        : nodes2_(bvh.nodes()), emit_(emit) {}

    LargeVector<Bvh4Node> run() {
        if (nodes2_.empty()) return {};
        // The root is always an inner node, even over a single leaf.
        out_.reserve(nodes2_.size() / 3 + 1);
        out_.emplace_back();
        fill(0, nodes2_[0].count > 0 ? std::vector<std::uint32_t>{0} : gather(0));
        return std::move(out_);
    }

  private:
    // The binary children of inner node `n`.
    std::vector<std::uint32_t> open(std::uint32_t n) const { return {n + 1, nodes2_[n].index}; }

    // Up to four binary nodes below `n`: its children, then repeatedly the inner one of
    // largest surface area replaced by its own two children (the greedy collapse).
    std::vector<std::uint32_t> gather(std::uint32_t n) const {
        std::vector<std::uint32_t> set = open(n);
        while (set.size() < 4) {
            int best = -1;
            double best_area = -1;
            for (std::size_t i = 0; i < set.size(); ++i) {
                const BvhNode& c = nodes2_[set[i]];
                if (c.count == 0 && c.bounds().half_area() > best_area) {
                    best_area = c.bounds().half_area();
                    best = static_cast<int>(i);
                }
            }
            if (best < 0) break;
            const std::uint32_t expand = set[best];
            set.erase(set.begin() + best);
            const auto kids = open(expand);
            set.insert(set.begin() + best, kids.begin(), kids.end());
        }
        return set;
    }

    // Fills 4-wide node `at` with the binary nodes `children`, building their subtrees.
    void fill(std::uint32_t at, const std::vector<std::uint32_t>& children) {
        std::uint32_t entries[4] = {Bvh4Node::kEmpty, Bvh4Node::kEmpty, Bvh4Node::kEmpty,
                                    Bvh4Node::kEmpty};
        Aabb boxes[4];
        for (std::size_t i = 0; i < children.size(); ++i) {
            const BvhNode& c = nodes2_[children[i]];
            boxes[i] = c.bounds();
            if (c.count > 0) {
                const Bvh4::ItemRange items = emit_(c.index, c.count);
                if (items.count > Bvh4::kMaxLeafItems)
                    throw std::logic_error("BVH4 leaf too large");
                entries[i] = Bvh4Node::leaf(items.first, items.count);
            } else {
                const auto index = static_cast<std::uint32_t>(out_.size());
                out_.emplace_back();
                fill(index, gather(children[i]));
                entries[i] = index;
            }
        }
        Bvh4Node& node = out_[at];
        for (int i = 0; i < 4; ++i) {
            node.child[i] = entries[i];
            for (int a = 0; a < 3; ++a) {
                const bool used = i < static_cast<int>(children.size());
                node.lo[a][i] = used ? float_down(boxes[i].lo[a]) : INFINITY;
                node.hi[a][i] = used ? float_up(boxes[i].hi[a]) : -INFINITY;
            }
        }
    }

    const LargeVector<BvhNode>& nodes2_;
    const std::function<Bvh4::ItemRange(std::uint32_t, std::uint32_t)>& emit_;
    LargeVector<Bvh4Node> out_;
};

}  // namespace

Bvh4 Bvh4::collapse(const Bvh& bvh,
                    const std::function<ItemRange(std::uint32_t, std::uint32_t)>& emit_leaf) {
    Bvh4 b;
    b.nodes_ = Collapser(bvh, emit_leaf).run();
    return b;
}

}  // namespace tessera::detail
