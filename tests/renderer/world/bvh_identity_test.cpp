// The World a scene builds, bit for bit: a hash of everything the build makes (the 4-wide
// nodes, the items in leaf order, the triangle blocks, the per-triangle data, the item boxes)
// against values recorded before the build was made faster. The build's speed-ups must keep
// the tree; a changed hash here means the tree changed, and with it the images.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "../../../bench/terrain.h"
#include "scene_files.h"
#include "tessera/world.h"
#include "world/bvh.h"
#include "world/world_data.h"

namespace tessera {
namespace {

// FNV-1a over bytes, 64 bits.
struct Hash {
    std::uint64_t h = 0xcbf29ce484222325ull;
    void bytes(const void* p, std::size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i)
            h = (h ^ b[i]) * 0x100000001b3ull;
    }
    template <class T>
    void value(const T& v) {
        bytes(&v, sizeof v);
    }
    template <class V>
    void array(const V& v) {
        value(v.size());
        if (!v.empty()) bytes(v.data(), v.size() * sizeof(v[0]));
    }
};

void add_vec(Hash& h, const Vec3& v) {
    h.value(v.x);
    h.value(v.y);
    h.value(v.z);
}

// Every array of the World that the build orders, and its counts (WorldInfo::bytes included:
// it counts the capacities, which the World's memory budget depends on).
std::uint64_t world_hash(const World& world) {
    const detail::WorldData& d = world.data();
    Hash h;
    h.value(d.bvh.nodes().size());
    for (const detail::Bvh4Node& n : d.bvh.nodes()) {
        h.value(n.lo);
        h.value(n.hi);
        h.value(n.child);
    }
    h.value(d.items.size());
    for (const detail::PrimRef& r : d.items)
        h.value(r.bits);
    h.array(d.triangle_blocks);
    h.value(d.triangle_info.size());
    for (const detail::TriangleInfo& t : d.triangle_info) {
        h.value(t.material);
        h.value(t.normals);
        h.value(t.object);
        h.value(t.slot);
    }
    h.value(d.item_bounds.size());
    for (const detail::Aabb& b : d.item_bounds) {
        add_vec(h, b.lo);
        add_vec(h, b.hi);
    }
    h.value(d.anchors.size());
    for (const Vec3& a : d.anchors)
        add_vec(h, a);
    h.value(d.spheres.size());
    for (const detail::SphereShape& s : d.spheres) {
        add_vec(h, s.center);
        h.value(s.radius);
    }
    h.array(d.sphere_material);
    h.value(d.polygons.size());
    for (const detail::PolygonShape& p : d.polygons) {
        add_vec(h, p.normal);
        add_vec(h, p.point);
        h.value(p.axis_u);
        h.value(p.axis_v);
        h.value(p.first);
        h.value(p.count);
    }
    h.array(d.polygon_material);
    h.array(d.item_neighbours);
    h.array(d.sphere_item);
    h.value(d.normal_corners.size());
    for (const auto& c : d.normal_corners)
        h.value(c);
    h.value(d.unit_normals.size());
    for (const Vec3& n : d.unit_normals)
        add_vec(h, n);
    const WorldInfo& info = world.info();
    h.value(info.triangles);
    h.value(info.triangles_dropped);
    h.value(info.primitives);
    h.value(info.bvh_nodes);
    h.value(info.bvh_bytes);
    h.value(info.bytes);
    return h.h;
}

// The binary tree itself: every node, the item order and the depth.
std::uint64_t bvh_hash(const detail::Bvh& bvh) {
    Hash h;
    h.value(bvh.nodes().size());
    for (const detail::BvhNode& n : bvh.nodes()) {
        h.value(n.lo);
        h.value(n.hi);
        h.value(n.index);
        h.value(n.count);
    }
    h.array(bvh.order());
    h.value(bvh.depth());
    return h.h;
}

Scene with_light(Scene s) {
    s.image = {32, 24};
    s.lights = {PointLight{{1, 20, -4}}};
    return s;
}

// Triangles at random, many of them repeated, some degenerate (dropped), some sharing a
// centroid (the same corners in another order, or turned about it), in several objects.
Scene triangle_soup(int count, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> pos(-10, 10), size(0.001, 0.5);
    Scene s;
    Mesh mesh;
    std::vector<Triangle> loose;
    for (int i = 0; i < count; ++i) {
        const Vec3 c{pos(rng), pos(rng) * 0.3, pos(rng)};
        const double r = size(rng);
        std::array<Vec3, 3> v{c + Vec3{r, 0, 0}, c + Vec3{-r, r, 0}, c + Vec3{0, -r, r}};
        const int kind = static_cast<int>(rng() % 8);
        switch (kind) {
            case 0:  // a degenerate triangle: a line
                v[2] = v[0] + (v[1] - v[0]) * 0.5;
                break;
            case 1:  // a point
                v[1] = v[2] = v[0];
                break;
            default:
                break;
        }
        const int copies = rng() % 5 == 0 ? 1 + static_cast<int>(rng() % 4) : 1;
        for (int k = 0; k < copies; ++k) {
            std::array<Vec3, 3> w = v;
            if (k % 2 == 1) std::swap(w[0], w[1]);  // same centroid, other orientation
            if (kind > 1 && rng() % 3 == 0) {       // a loose triangle may not be degenerate
                loose.push_back(Triangle{w, std::nullopt, {}});
            } else {
                const auto base = static_cast<std::uint32_t>(mesh.positions.size());
                mesh.positions.insert(mesh.positions.end(), w.begin(), w.end());
                mesh.triangles.push_back({base, base + 1, base + 2});
            }
        }
    }
    s.objects.push_back(std::move(mesh));
    for (Triangle& t : loose)
        s.objects.push_back(std::move(t));
    return with_light(std::move(s));
}

// Spheres, polygons, loose triangles and meshes (one mirrored, one with normals) together.
Scene mixed(int spheres, int polygons, int grid, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> pos(-5, 5), radius(0.01, 0.7);
    Scene s;
    s.materials["red"] = Material{};
    for (int i = 0; i < spheres; ++i) {
        const Vec3 c{pos(rng), pos(rng), pos(rng)};
        tessera::Sphere sphere;
        sphere.center = c;
        sphere.radius = radius(rng);
        s.objects.emplace_back(sphere);
        if (i % 7 == 0) {
            sphere.radius = 0.5;
            sphere.material = std::string("red");
            s.objects.emplace_back(std::move(sphere));
        }
    }
    for (int i = 0; i < polygons; ++i) {
        const Vec3 c{pos(rng), pos(rng), pos(rng)};
        s.objects.push_back(
            Polygon{{c, c + Vec3{1, 0, 0}, c + Vec3{1, 1, 0}, c + Vec3{0, 1, 0}}, {}});
    }
    for (int m = 0; m < 3; ++m) {
        Mesh mesh = bench::terrain(grid);
        if (m == 1) mesh.transform.scale = {-1, 1, 1};
        if (m == 2) {
            mesh.normals.clear();
            mesh.transform.translate = {0, 3, 0};
            mesh.transform.rotate = {10, 20, 30};
        }
        s.objects.push_back(std::move(mesh));
        s.objects.push_back(Triangle{
            {Vec3{0, 0, 1.0 * m}, Vec3{1, 0, 1.0 * m}, Vec3{0, 1, 1.0 * m}}, std::nullopt, {}});
    }
    return with_light(std::move(s));
}

// Triangles ever farther apart along x (x = 1.5^i): a lopsided tree, deep enough for the
// median splits past the SAH's depth limit; and a stack of triangles all on one centroid.
Scene lopsided_and_stacked() {
    Scene s;
    Mesh line, stack;
    for (int i = 0; i < 150; ++i) {
        const double x = std::pow(1.5, i);
        const auto base = static_cast<std::uint32_t>(line.positions.size());
        line.positions.insert(line.positions.end(),
                              {Vec3{x, 0, 0}, Vec3{x + 0.5, 1, 0}, Vec3{x, 0, 1}});
        line.triangles.push_back({base, base + 1, base + 2});
    }
    for (int i = 0; i < 300; ++i) {
        const double a = 0.01 * i;
        const Vec3 u{std::cos(a), std::sin(a), 0}, v{-std::sin(a), std::cos(a), 0.3};
        const auto base = static_cast<std::uint32_t>(stack.positions.size());
        stack.positions.insert(stack.positions.end(), {u, v, Vec3{0, 0, 0} - u - v});
        stack.triangles.push_back({base, base + 1, base + 2});
    }
    s.objects.push_back(std::move(line));
    s.objects.push_back(std::move(stack));
    return with_light(std::move(s));
}

// Triangles whose boxes start at x = -0 or +0 at random: a node's bound of such boxes has the
// sign of the zero last taken in order (minps keeps its second operand when both are equal),
// which the build must keep however it gathers the bounds.
Scene signed_zeros() {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> pos(-3, 3);
    Scene s;
    // Loose triangles: a mesh's transform would turn -0 into +0 (-0 + 0).
    for (int i = 0; i < 6000; ++i) {
        const double x0 = rng() % 2 == 0 ? 0.0 : -0.0, y = pos(rng), z = pos(rng);
        Triangle t;
        t.vertices = {Vec3{x0, y, z}, Vec3{0.01 * (i % 7 + 1), y + 0.05, z}, Vec3{x0, y, z + 0.05}};
        s.objects.emplace_back(std::move(t));
    }
    return with_light(std::move(s));
}

// Records each hash this test computes, for a deliberate change of the tree: run with
// TESSERA_PRINT_HASHES=1 to print them.
void expect_hash(const std::string& name, std::uint64_t got, std::uint64_t recorded) {
    if (std::getenv("TESSERA_PRINT_HASHES"))
        std::printf("    {\"%s\", 0x%016llxull},\n", name.c_str(),
                    static_cast<unsigned long long>(got));
    EXPECT_EQ(got, recorded) << name << ": the World differs from the one recorded";
}

// Recorded from the build before the one-thread build speed-ups (git commit
// b9a98fcacfb4ee6ee92658a6770def052013b5b5, World build of that tree). A change here means
// the tree changed, and with it the images.
struct Recorded {
    const char* name;
    std::uint64_t hash;
};
constexpr Recorded kRecorded[] = {
    {"terrain30k", 0x81f36a16ff5120b4ull},     {"terrain250k", 0x30a95238a3fa8039ull},
    {"soup", 0x3c9ecd2cb15e4279ull},           {"mixed_small", 0x9b5f1bf792d50cdfull},
    {"mixed_large", 0x7e5a7ba3fceb3b78ull},    {"lopsided", 0x7267c9a56a074acbull},
    {"signed_zeros", 0x9cc30291ad86ce67ull},   {"glass", 0x26b6732073d17e01ull},
    {"mesh-obj", 0x20328d1fba352c5dull},       {"minimal", 0x34aac7e6d41f170cull},
    {"seed-classic", 0x61e7629aa34d4c5cull},   {"soft-shadows", 0xd8f440ca3f5648abull},
    {"whitted", 0xcf9adb1881c322cdull},        {"bvh_random", 0x2674fea974ae14dfull},
    {"bvh_random_mix", 0xe3a7fdb64eee9515ull},
};

std::uint64_t recorded(const std::string& name) {
    for (const Recorded& r : kRecorded) {
        if (name == r.name) return r.hash;
    }
    ADD_FAILURE() << "no recorded hash for " << name;
    return 0;
}

// The World of `scene` on 1 and 2 threads (the two-thread build splits the top levels),
// against the recorded hash.
void expect_world(const std::string& name, const Scene& scene) {
    for (int threads : {1, 2}) {
        const World world(scene, threads);
        if (threads == 1) {
            expect_hash(name, world_hash(world), recorded(name));
        } else {
            EXPECT_EQ(world_hash(world), recorded(name)) << name << " on 2 threads";
        }
    }
}

TEST(BvhIdentity, TerrainWorldIsTheRecordedOne) {
    expect_world("terrain30k", bench::terrain_scene(30000, 32, 24));
    expect_world("terrain250k", bench::terrain_scene(250000, 32, 24));
}

TEST(BvhIdentity, TriangleSoupWorldIsTheRecordedOne) {
    expect_world("soup", triangle_soup(25000, 7));
}

TEST(BvhIdentity, MixedWorldsAreTheRecordedOnes) {
    expect_world("mixed_small", mixed(12, 5, 3, 11));  // few enough items to keep their boxes
    expect_world("mixed_large", mixed(3000, 500, 60, 12));
}

TEST(BvhIdentity, LopsidedAndStackedWorldIsTheRecordedOne) {
    expect_world("lopsided", lopsided_and_stacked());
}

TEST(BvhIdentity, SignedZeroBoundsWorldIsTheRecordedOne) {
    expect_world("signed_zeros", signed_zeros());
}

TEST(BvhIdentity, ExampleSceneWorldsAreTheRecordedOnes) {
    for (const char* name :
         {"glass", "mesh-obj", "minimal", "seed-classic", "soft-shadows", "whitted"})
        expect_world(name, testing::example_scene(name));
}

// Bvh::build over boxes directly: random boxes, some repeated, some points, some huge, with
// grouped and single items mixed.
TEST(BvhIdentity, BinaryTreeOverRandomBoxesIsTheRecordedOne) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> pos(-100, 100), size(0, 3);
    std::vector<detail::Aabb> boxes;
    std::vector<bool> grouped;
    for (int i = 0; i < 40000; ++i) {
        detail::Aabb b;
        const Vec3 c{pos(rng), pos(rng), pos(rng) * 0.01};
        const double r = rng() % 10 == 0 ? 0 : size(rng);
        b.extend(c - Vec3{r, r, r});
        b.extend(c + Vec3{r * 2, r, r * 0.5});
        if (rng() % 1000 == 0) b.extend(Vec3{1e300, 0, 0});
        boxes.push_back(b);
        if (rng() % 6 == 0) boxes.push_back(b);
        grouped.push_back(rng() % 4 != 0);
    }
    grouped.resize(boxes.size(), true);
    for (unsigned threads : {1u, 2u}) {
        const std::uint64_t plain = bvh_hash(detail::Bvh::build(boxes, {}, threads));
        const std::uint64_t mix = bvh_hash(detail::Bvh::build(boxes, grouped, threads));
        if (threads == 1) {
            expect_hash("bvh_random", plain, recorded("bvh_random"));
            expect_hash("bvh_random_mix", mix, recorded("bvh_random_mix"));
        } else {
            EXPECT_EQ(plain, recorded("bvh_random"));
            EXPECT_EQ(mix, recorded("bvh_random_mix"));
        }
    }
}

}  // namespace
}  // namespace tessera
