// The BVH against brute force, and its structure: every item once, bounds that nest, leaves
// no larger than allowed, bounded depth for degenerate input.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "bvh.h"
#include "triangle_shape.h"

namespace tessera::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<TriangleShape> random_triangles(int n, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> pos(-10, 10), off(-0.5, 0.5);
    std::vector<TriangleShape> tris;
    for (int i = 0; i < n; ++i) {
        const Vec3 c{pos(rng), pos(rng), pos(rng)};
        tris.push_back({c + Vec3{off(rng), off(rng), off(rng)},
                        c + Vec3{off(rng), off(rng), off(rng)},
                        c + Vec3{off(rng), off(rng), off(rng)}});
    }
    return tris;
}

std::vector<Aabb> boxes_of(const std::vector<TriangleShape>& tris) {
    std::vector<Aabb> boxes;
    for (const auto& t : tris) {
        Aabb b;
        b.extend(t.p0);
        b.extend(t.p1);
        b.extend(t.p2);
        boxes.push_back(b);
    }
    return boxes;
}

bool contains(const Aabb& outer, const Aabb& inner) {
    return outer.lo.x <= inner.lo.x && outer.lo.y <= inner.lo.y && outer.lo.z <= inner.lo.z &&
           outer.hi.x >= inner.hi.x && outer.hi.y >= inner.hi.y && outer.hi.z >= inner.hi.z;
}

// Checks the subtree at `node`; returns the number of items below it.
std::size_t check_node(const Bvh& bvh, const std::vector<Aabb>& boxes, std::uint32_t node,
                       std::vector<int>& seen) {
    const BvhNode& n = bvh.nodes()[node];
    if (n.count > 0) {
        EXPECT_LE(n.count, Bvh::kMaxLeaf);
        for (std::uint32_t i = n.index; i < n.index + n.count; ++i) {
            ++seen[bvh.order()[i]];
            EXPECT_TRUE(contains(n.bounds, boxes[bvh.order()[i]]));
        }
        return n.count;
    }
    EXPECT_TRUE(contains(n.bounds, bvh.nodes()[node + 1].bounds));
    EXPECT_TRUE(contains(n.bounds, bvh.nodes()[n.index].bounds));
    return check_node(bvh, boxes, node + 1, seen) + check_node(bvh, boxes, n.index, seen);
}

TEST(Bvh, EmptySceneHasNoHits) {
    const Bvh bvh = Bvh::build({});
    double tmax = kInf;
    bool visited = false;
    bvh.traverse(TraversalRay({{0, 0, 0}, {0, 0, 1}}), tmax, [&](auto, auto, double&) {
        visited = true;
        return false;
    });
    EXPECT_FALSE(visited);
}

TEST(Bvh, EveryItemInExactlyOneLeaf) {
    std::mt19937_64 rng(12111);
    const auto tris = random_triangles(5000, rng);
    const auto boxes = boxes_of(tris);
    const Bvh bvh = Bvh::build(boxes);
    std::vector<int> seen(tris.size(), 0);
    EXPECT_EQ(check_node(bvh, boxes, 0, seen), tris.size());
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
    EXPECT_LT(bvh.depth(), Bvh::kStackSize);
}

TEST(Bvh, ClosestHitEqualsBruteForce) {
    std::mt19937_64 rng(4242);
    const auto tris = random_triangles(3000, rng);
    const Bvh bvh = Bvh::build(boxes_of(tris));
    std::uniform_real_distribution<double> u(-1, 1);
    int hits = 0;
    for (int i = 0; i < 2000; ++i) {
        const Ray r{{u(rng) * 12, u(rng) * 12, -15},
                    normalize(Vec3{u(rng) * 0.5, u(rng) * 0.5, 1})};
        const TraversalRay tr(r);
        double best = kInf;
        for (const auto& t : tris) {
            TriangleHit h;
            if (intersect_triangle(t, tr, best, h)) best = h.t;
        }
        double tmax = kInf;
        bvh.traverse(tr, tmax, [&](std::uint32_t first, std::uint32_t count, double& t_max) {
            for (std::uint32_t k = first; k < first + count; ++k) {
                TriangleHit h;
                if (intersect_triangle(tris[bvh.order()[k]], tr, t_max, h)) t_max = h.t;
            }
            return false;
        });
        EXPECT_EQ(tmax, best) << "ray " << i;
        hits += best < kInf;
    }
    EXPECT_GT(hits, 100);  // the test means something only if many rays hit
}

TEST(Bvh, IdenticalBoxesStillBuildAShallowTree) {
    std::vector<Aabb> boxes(10000);
    for (auto& b : boxes) {
        b.extend(Vec3{0, 0, 0});
        b.extend(Vec3{1, 1, 1});
    }
    const Bvh bvh = Bvh::build(boxes);
    std::vector<int> seen(boxes.size(), 0);
    EXPECT_EQ(check_node(bvh, boxes, 0, seen), boxes.size());
    EXPECT_LE(bvh.depth(), 20);
}

TEST(Bvh, LopsidedInputKeepsTheDepthBounded) {
    // Exponentially spaced items: the SAH would peel them off one by one.
    std::vector<Aabb> boxes;
    for (int i = 0; i < 2000; ++i) {
        Aabb b;
        const double x = std::ldexp(1.0, i % 1000) * (i < 1000 ? 1 : -1);
        b.extend(Vec3{x, 0, 0});
        b.extend(Vec3{x + 1e-3, 1, 1});
        boxes.push_back(b);
    }
    const Bvh bvh = Bvh::build(boxes);
    std::vector<int> seen(boxes.size(), 0);
    EXPECT_EQ(check_node(bvh, boxes, 0, seen), boxes.size());
    EXPECT_LT(bvh.depth(), Bvh::kStackSize);
}

TEST(Bvh, BoxTestNeverMissesByRounding) {
    Aabb b;
    b.extend(Vec3{0, 0, 0});
    b.extend(Vec3{1, 1, 1});
    // A ray along the box's face, and a ray with a zero direction component whose origin lies
    // exactly on a slab (0 * inf): both touch the box.
    EXPECT_TRUE(hits_box(b, TraversalRay({{0, 0.5, -1}, {0, 0, 1}}), kInf));
    EXPECT_TRUE(hits_box(b, TraversalRay({{1, 1, -1}, {0, 0, 1}}), kInf));
    EXPECT_FALSE(hits_box(b, TraversalRay({{1.0000001, 0.5, -1}, {0, 0, 1}}), kInf));
    EXPECT_FALSE(hits_box(b, TraversalRay({{0.5, 0.5, -1}, {0, 0, 1}}), 0.5));
}

}  // namespace
}  // namespace tessera::detail
