// The BVHs: the binary build (every item once, bounds that nest, bounded depth for degenerate
// input), its 4-wide form, and the traversal against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "tessera/world.h"
#include "trace/intersect.h"
#include "trace/traversal.h"
#include "world/bvh.h"
#include "world/bvh4.h"

namespace tessera::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Aabb box(const Vec3& lo, const Vec3& hi) {
    Aabb b;
    b.extend(lo);
    b.extend(hi);
    return b;
}

std::vector<Aabb> random_boxes(int n, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> pos(-10, 10), size(0.01, 1);
    std::vector<Aabb> boxes;
    for (int i = 0; i < n; ++i) {
        const Vec3 lo{pos(rng), pos(rng), pos(rng)};
        boxes.push_back(box(lo, lo + Vec3{size(rng), size(rng), size(rng)}));
    }
    return boxes;
}

bool contains(const Aabb& outer, const Aabb& inner) {
    return outer.lo.x <= inner.lo.x && outer.lo.y <= inner.lo.y && outer.lo.z <= inner.lo.z &&
           outer.hi.x >= inner.hi.x && outer.hi.y >= inner.hi.y && outer.hi.z >= inner.hi.z;
}

// Checks the binary subtree at `node`; returns the number of items below it.
std::size_t check_node(const Bvh& bvh, const std::vector<Aabb>& boxes, std::uint32_t node,
                       std::vector<int>& seen) {
    const BvhNode& n = bvh.nodes()[node];
    if (n.count > 0) {
        EXPECT_LE(n.count, Bvh::kMaxLeaf);
        for (std::uint32_t i = n.index; i < n.index + n.count; ++i) {
            ++seen[bvh.order()[i]];
            EXPECT_TRUE(contains(n.bounds(), boxes[bvh.order()[i]]));
        }
        return n.count;
    }
    EXPECT_TRUE(contains(n.bounds(), bvh.nodes()[node + 1].bounds()));
    EXPECT_TRUE(contains(n.bounds(), bvh.nodes()[n.index].bounds()));
    return check_node(bvh, boxes, node + 1, seen) + check_node(bvh, boxes, n.index, seen);
}

void expect_each_item_once(const Bvh& bvh, const std::vector<Aabb>& boxes) {
    std::vector<int> seen(boxes.size(), 0);
    EXPECT_EQ(check_node(bvh, boxes, 0, seen), boxes.size());
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
    EXPECT_LT(bvh.depth(), Bvh::kDepthBound);
}

TEST(Bvh, EveryItemInExactlyOneLeaf) {
    std::mt19937_64 rng(12111);
    const auto boxes = random_boxes(5000, rng);
    expect_each_item_once(Bvh::build(boxes), boxes);
    std::vector<bool> grouped(boxes.size());
    for (std::size_t i = 0; i < grouped.size(); i += 2)
        grouped[i] = true;
    expect_each_item_once(Bvh::build(boxes, grouped), boxes);
}

TEST(Bvh, ThreadsBuildTheSameTree) {
    // Enough items for the top levels to be split before subtrees are handed to threads.
    std::mt19937_64 rng(4242);
    const auto boxes = random_boxes(300000, rng);
    const Bvh one = Bvh::build(boxes, {}, 1);
    expect_each_item_once(one, boxes);
    for (unsigned threads : {2u, 3u, 8u}) {
        const Bvh many = Bvh::build(boxes, {}, threads);
        ASSERT_EQ(many.nodes().size(), one.nodes().size()) << threads;
        EXPECT_TRUE(many.order() == one.order()) << threads;
        EXPECT_EQ(many.depth(), one.depth()) << threads;
        bool same = true;
        for (std::size_t i = 0; i < one.nodes().size() && same; ++i) {
            const BvhNode &a = one.nodes()[i], &b = many.nodes()[i];
            same = a.index == b.index && a.count == b.count && a.bounds().lo == b.bounds().lo &&
                   a.bounds().hi == b.bounds().hi;
        }
        EXPECT_TRUE(same) << threads;
    }
}

TEST(Bvh, IdenticalBoxesStillBuildAShallowTree) {
    const std::vector<Aabb> boxes(10000, box({0, 0, 0}, {1, 1, 1}));
    const Bvh bvh = Bvh::build(boxes);
    expect_each_item_once(bvh, boxes);
    EXPECT_LE(bvh.depth(), 20);
}

TEST(Bvh, LopsidedInputKeepsTheDepthBounded) {
    // Exponentially spaced items: the SAH would peel them off one by one.
    std::vector<Aabb> boxes;
    for (int i = 0; i < 2000; ++i) {
        const double x = std::ldexp(1.0, i % 1000) * (i < 1000 ? 1 : -1);
        boxes.push_back(box({x, 0, 0}, {x + 1e-3, 1, 1}));
    }
    expect_each_item_once(Bvh::build(boxes), boxes);
}

TEST(Bvh, BoxesBeyondFloatRangeStillSplit) {
    // The build bins in single precision: boxes past float's range become infinite there
    // (their centres are taken from boxes clamped to the finite floats). Nested boxes of
    // every size up to 1e300 around ordinary ones: every item still in exactly one leaf,
    // and the bounds rounded outward to infinity.
    std::mt19937_64 rng(99);
    auto boxes = random_boxes(2000, rng);
    for (int i = 0; i < 200; ++i) {
        const double r = std::ldexp(1.0, 5 * i - 10);
        boxes.push_back(box({-r, -r, 0}, {r, r, 1}));
        boxes.push_back(box({1e300, 0, 0}, {1.5e300 + r, 1, 1}));
    }
    const Bvh bvh = Bvh::build(boxes);
    expect_each_item_once(bvh, boxes);
    EXPECT_EQ(bvh.nodes()[0].bounds().hi.x, kInf);  // rounded outward, past float's range
}

TEST(Bvh, CollapsedTreeCoversEveryLeafOnce) {
    std::mt19937_64 rng(7);
    const auto boxes = random_boxes(3000, rng);
    const Bvh bvh = Bvh::build(boxes);
    std::uint32_t emitted = 0, next_item = 0;
    const Bvh4 wide = Bvh4::collapse(bvh, [&](std::uint32_t first, std::uint32_t count) {
        EXPECT_EQ(first, emitted);  // binary leaves come in order
        emitted += count;
        const std::uint32_t at = next_item;
        next_item += count;
        return Bvh4::ItemRange{at, count};
    });
    EXPECT_EQ(emitted, boxes.size());
    // Every item range appears in exactly one leaf entry, inside its node's float box.
    std::vector<int> covered(next_item, 0);
    for (const Bvh4Node& n : wide.nodes()) {
        for (int c = 0; c < 4; ++c) {
            if (!Bvh4Node::is_leaf(n.child[c]) || n.child[c] == Bvh4Node::kEmpty) continue;
            for (std::uint32_t i = 0; i < Bvh4Node::leaf_count(n.child[c]); ++i) {
                const std::uint32_t item = Bvh4Node::leaf_first(n.child[c]) + i;
                ++covered[item];
                const Aabb& b = boxes[bvh.order()[item]];
                for (int a = 0; a < 3; ++a) {
                    EXPECT_LE(n.lo[a][c], b.lo[a]);
                    EXPECT_GE(n.hi[a][c], b.hi[a]);
                }
            }
        }
    }
    EXPECT_TRUE(std::all_of(covered.begin(), covered.end(), [](int c) { return c == 1; }));
}

// Exact slab test in double, for reference.
bool enters(const Aabb& b, const Ray& r, double tmax) {
    double t0 = 0, t1 = tmax;
    for (int a = 0; a < 3; ++a) {
        if (r.dir[a] == 0) {
            if (r.origin[a] < b.lo[a] || r.origin[a] > b.hi[a]) return false;
            continue;
        }
        double n = (b.lo[a] - r.origin[a]) / r.dir[a], f = (b.hi[a] - r.origin[a]) / r.dir[a];
        if (n > f) std::swap(n, f);
        t0 = std::max(t0, n);
        t1 = std::min(t1, f);
    }
    return t0 <= t1;
}

TEST(Bvh, SinglePrecisionBoxTestNeverMissesABoxTheDoubleRayEnters) {
    // Boxes rounded out to float, rays from origins that float cannot represent: every box
    // the exact double test says the ray enters must be entered by the SSE test too.
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> u(-1, 1);
    int entered = 0;
    for (double scale : {1e-3, 1.0, 1e3, 1e7}) {
        for (int i = 0; i < 20000; ++i) {
            Bvh4Node node{};
            Aabb boxes[4];
            for (int c = 0; c < 4; ++c) {
                const Vec3 lo = Vec3{u(rng), u(rng), u(rng)} * scale;
                boxes[c] =
                    box(lo, lo + Vec3{std::fabs(u(rng)), std::fabs(u(rng)), 0} * (0.1 * scale));
                for (int a = 0; a < 3; ++a) {
                    node.lo[a][c] = float_down(boxes[c].lo[a]);
                    node.hi[a][c] = float_up(boxes[c].hi[a]);
                }
            }
            // Aim near a box corner, so that grazing rays are common.
            const Vec3 target = boxes[i % 4].hi + Vec3{u(rng), u(rng), u(rng)} * (1e-7 * scale);
            const Vec3 origin = Vec3{u(rng), u(rng), u(rng)} * (3 * scale);
            const Ray r{origin, normalize(target - origin)};
            const double tmax = (i % 3 == 0) ? kInf : length(target - origin);
            __m128 tnear;
            const int mask = hit_children(node, BoxRay(r), _mm_set1_ps(float_up(tmax)), tnear);
            for (int c = 0; c < 4; ++c) {
                if (enters(boxes[c], r, tmax)) {
                    ++entered;
                    ASSERT_TRUE(mask & (1 << c)) << "scale " << scale << " ray " << i;
                }
            }
        }
    }
    EXPECT_GT(entered, 10000);
}

// A random triangle soup, as one mesh.
Mesh soup(int n, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> pos(-10, 10), off(-0.5, 0.5);
    Mesh m;
    for (int i = 0; i < n; ++i) {
        const Vec3 c{pos(rng), pos(rng), pos(rng)};
        for (int k = 0; k < 3; ++k)
            m.positions.push_back(c + Vec3{off(rng), off(rng), off(rng)});
        const auto b = static_cast<std::uint32_t>(3 * i);
        m.triangles.push_back({b, b + 1, b + 2});
    }
    return m;
}

TEST(Bvh, ClosestHitEqualsBruteForce) {
    std::mt19937_64 rng(4242);
    Scene s;
    s.objects.push_back(soup(3000, rng));
    std::uniform_real_distribution<double> place(-10, 10);
    for (int i = 0; i < 50; ++i) {
        Sphere ball;
        ball.center = {place(rng), 0, place(rng)};
        ball.radius = 0.3;
        s.objects.emplace_back(std::move(ball));
    }
    const World world(s);
    const WorldData& w = world.data();
    std::uniform_real_distribution<double> u(-1, 1);
    int hits = 0;
    for (int i = 0; i < 2000; ++i) {
        const Ray r{{u(rng) * 12, u(rng) * 12, -15},
                    normalize(Vec3{u(rng) * 0.5, u(rng) * 0.5, 1})};
        // Every item, in order, through the same primitive tests.
        double best = kInf;
        const ShearRay shear(r.dir);
        for (const PrimRef ref : w.items) {
            if (ref.kind() == PrimKind::triangle) {
                const Triangle4& b = w.triangle_blocks[ref.index()];
                float t[4], b1[4], b2[4];
                LeafRay leaf_ray(r);  // the block's own units and local origin
                const float* o = leaf_ray.local_origin(w, b);
                const int mask = intersect4(b, o, shear, INFINITY, t, b1, b2);
                for (int l = 0; l < 4; ++l) {
                    if (mask & (1 << l)) best = std::min(best, leaf_ray.to_ray(t[l]));
                }
            } else {
                double t0, t1;
                if (sphere_roots(w.spheres[ref.index()], r.origin, r.dir, t0, t1)) {
                    const double t = t0 > 0 ? t0 : t1;
                    if (t > 0) best = std::min(best, t);
                }
            }
        }
        Hit hit;
        const bool found = closest_hit(w, r, hit);
        ASSERT_EQ(found, best < kInf) << "ray " << i;
        if (found) {
            ASSERT_EQ(hit.t, best) << "ray " << i;
            ++hits;
        }
    }
    EXPECT_GT(hits, 100);  // the test means something only if many rays hit
}

// traverse_packet_any() against traverse_any() ray by ray: each ray must be offered the very
// same leaves in the very same order, also when it stops early (after `stop` of them) while
// the others go on. For both box tests, SSE and AVX, whichever the processor would get.
class PacketWalk : public ::testing::TestWithParam<bool> {
  protected:
    static constexpr std::size_t kNever = std::size_t{1} << 30;

    // A search that records the leaves it is shown, and stops after `stop` of them.
    struct Recorder {
        std::size_t stop = kNever;
        std::vector<std::uint32_t> leaves;
        bool done() const { return leaves.size() >= stop; }
        void visit_leaf(std::uint32_t first, std::uint32_t count) {
            leaves.push_back(first << 4 | count);
        }
    };

    void SetUp() override {
        if (GetParam() && !cpu_has_avx()) GTEST_SKIP() << "this processor has no AVX";
    }

    // The packet walk under test; then the leaves of each ray's walk alone, which must be
    // the ones it was shown. Returns the number of leaves the rays were shown.
    std::size_t walk_and_compare(const Bvh4& bvh, const Ray* rays, const double* tmax,
                                 Recorder* recorders, int count) const {
        Recorder* search[kPacketSize];
        for (int i = 0; i < count; ++i)
            search[i] = &recorders[i];
        if (GetParam()) {
            traverse_packet_any_avx(bvh, rays, tmax, search, count);
        } else {
            traverse_packet_any_with<PacketBoxTests>(bvh, rays, tmax, search, count);
        }
        std::size_t visits = 0;
        for (int i = 0; i < count; ++i) {
            std::vector<std::uint32_t> alone;
            if (recorders[i].stop > 0) {
                traverse_any(bvh, rays[i], tmax[i], [&](std::uint32_t first, std::uint32_t n) {
                    alone.push_back(first << 4 | n);
                    return alone.size() >= recorders[i].stop;
                });
            }
            EXPECT_EQ(recorders[i].leaves, alone) << "ray " << i;
            visits += alone.size();
        }
        return visits;
    }
};

// Packets: the shadow rays of neighbouring points toward one light, rays from one point, and
// rays from anywhere to anywhere (whose pairs of rays, in the AVX tests, face the boxes from
// different sides).
TEST_P(PacketWalk, ShowsEachRayTheLeavesOfItsOwnWalk) {
    std::mt19937_64 rng(77);
    Scene s;
    s.objects.push_back(soup(3000, rng));
    const World world(s);
    const Bvh4& bvh = world.data().bvh;
    ASSERT_GE(bvh.nodes().size(), kPacketMinNodes);
    std::uniform_real_distribution<double> u(-1, 1);
    std::uniform_int_distribution<std::size_t> stop_after(0, 6);
    std::size_t visits = 0, stopped = 0;
    for (int packet = 0; packet < 300; ++packet) {
        const int count = 1 + packet % kPacketSize;
        const Vec3 light{u(rng) * 15, 15, u(rng) * 15};
        const Vec3 spot{u(rng) * 8, u(rng) * 8, u(rng) * 8};
        Ray rays[kPacketSize];
        double tmax[kPacketSize];
        Recorder recorders[kPacketSize];
        for (int i = 0; i < count; ++i) {
            Vec3 from = spot + Vec3{u(rng), u(rng), u(rng)} * 0.2, to = light;
            if (packet % 3 == 1) from = spot;
            if (packet % 3 == 2) to = Vec3{u(rng), u(rng), u(rng)} * 12;
            rays[i] = {from, normalize(to - from)};
            tmax[i] = i % 4 == 0 ? kInf : length(to - from);
            // Most rays see every leaf on their way; some stop early, one at the outset.
            if (i % 3 == 0) recorders[i].stop = stop_after(rng);
        }
        SCOPED_TRACE("packet " + std::to_string(packet));
        visits += walk_and_compare(bvh, rays, tmax, recorders, count);
        for (int i = 0; i < count; ++i) {
            stopped += recorders[i].stop < kNever && recorders[i].stop > 0 &&
                       recorders[i].leaves.size() == recorders[i].stop;
        }
    }
    EXPECT_GT(visits, 10000);  // many leaves on the way, and
    EXPECT_GT(stopped, 300);   // many rays stopped while their packet went on
}

// Where box tests meet their edge cases: boxes flat in one axis with integer faces, and rays
// along the axes from points on those faces (0 times an infinite reciprocal, NaN) or along
// lattice diagonals (entry and exit distances equal at edges and corners).
TEST_P(PacketWalk, AgreesAlongTheAxesAndOnTheFaces) {
    std::mt19937_64 rng(5);
    std::uniform_int_distribution<int> cell(-6, 5), axis(0, 2);
    Mesh m;
    for (int i = 0; i < 1500; ++i) {
        const Vec3 c{double(cell(rng)), double(cell(rng)), double(cell(rng))};
        const int a = axis(rng), b = (a + 1) % 3;
        Vec3 du, dv;
        du[a] = 1;
        dv[b] = 1;
        const auto base = static_cast<std::uint32_t>(m.positions.size());
        for (const Vec3& corner : {c, c + du, c + du + dv, c + dv})
            m.positions.push_back(corner);
        m.triangles.push_back({base, base + 1, base + 2});
        m.triangles.push_back({base, base + 2, base + 3});
    }
    Scene s;
    s.objects.push_back(std::move(m));
    const World world(s);
    const Bvh4& bvh = world.data().bvh;
    ASSERT_GE(bvh.nodes().size(), kPacketMinNodes);
    const Vec3 directions[] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},  {0, -1, 0}, {0, 0, 1},
                               {0, 0, -1}, {1, 1, 0},  {1, -1, 1}, {-1, 1, 1}, {0, -1, -1}};
    std::uniform_int_distribution<std::size_t> pick(0, std::size(directions) - 1);
    std::size_t visits = 0;
    for (int packet = 0; packet < 200; ++packet) {
        const int count = 1 + packet % kPacketSize;
        Ray rays[kPacketSize];
        double tmax[kPacketSize];
        Recorder recorders[kPacketSize];
        for (int i = 0; i < count; ++i) {
            rays[i] = {Vec3{double(cell(rng)), double(cell(rng)), double(cell(rng))},
                       normalize(directions[pick(rng)])};
            tmax[i] = i % 2 == 0 ? kInf : 3.0;
        }
        SCOPED_TRACE("packet " + std::to_string(packet));
        visits += walk_and_compare(bvh, rays, tmax, recorders, count);
    }
    EXPECT_GT(visits, 3000);
}

INSTANTIATE_TEST_SUITE_P(Bvh, PacketWalk, ::testing::Values(false, true),
                         [](const auto& p) { return p.param ? "Avx" : "Sse"; });

// A ray's origin rounded outward to floats, four lanes at a time, is float_down() and
// float_up() bit for bit: at zero of either sign, at floats exactly, past the float range,
// and at random doubles of every magnitude and sign.
TEST(BoxRay, RoundsOutwardAsFloatDownAndUp) {
    std::vector<double> values{0.0,
                               -0.0,
                               1.0,
                               -1.0,
                               0.1,
                               -0.1,
                               1e-45,
                               -1e-45,
                               1e-50,
                               -1e-50,
                               3.4028234663852886e38,
                               1e39,
                               -1e39,
                               std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity(),
                               static_cast<double>(std::numeric_limits<float>::denorm_min())};
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> mantissa(-1, 1);
    std::uniform_int_distribution<int> exponent(-160, 140);
    for (int i = 0; i < 30000; ++i)
        values.push_back(std::ldexp(mantissa(rng), exponent(rng)));
    const auto bits = [](float f) { return std::bit_cast<std::uint32_t>(f); };
    for (std::size_t i = 0; i + 2 < values.size(); ++i) {
        const Vec3 p{values[i], values[i + 1], values[i + 2]};
        alignas(16) float down[4], up[4];
        BoxRay::round_outward(p, down, up);
        for (int a = 0; a < 3; ++a) {
            ASSERT_EQ(bits(down[a]), bits(float_down(p[a]))) << p[a];
            ASSERT_EQ(bits(up[a]), bits(float_up(p[a]))) << p[a];
        }
    }
}

TEST(Bvh, EmptySceneHasNoHits) {
    const World world(Scene{});
    Hit hit;
    EXPECT_FALSE(closest_hit(world.data(), {{0, 0, 0}, {0, 0, 1}}, hit));
    EXPECT_FALSE(occluded(world.data(), {{0, 0, 0}, {0, 0, 1}}, kInf));
}

}  // namespace
}  // namespace tessera::detail
