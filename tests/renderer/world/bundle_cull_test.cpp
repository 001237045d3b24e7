// The bundle culls (bundle_cull.h): shadow rays toward an area light and camera rays from one
// origin that test only the culled items get exactly the answer of the full search, and the
// culls do drop items.
#include <gtest/gtest.h>

#include <random>

#include "cluttered_scene.h"
#include "tessera/world.h"
#include "trace/intersect.h"
#include "world/bundle_cull.h"

namespace tessera::detail {
namespace {

// An area light as the world holds it: only its rectangle matters to the cull.
LightSource rect_light(const Vec3& corner, const Vec3& edge_u, const Vec3& edge_v) {
    LightSource light;
    light.area = true;
    light.position = corner;
    light.edge_u = edge_u;
    light.edge_v = edge_v;
    return light;
}

TEST(BundleCull, LightCulledRaysFindExactlyWhatTheFullSearchFinds) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    const World world(cluttered_scene(rng));
    const WorldData& w = world.data();
    ASSERT_FALSE(w.item_bounds.empty());
    const LightSource light = rect_light({-3, 7, -3}, {6, 0, 0}, {0, 0.5, 6});
    ItemList items;
    CullTally tally;
    for (int p = 0; p < 2000; ++p) {
        // Points on the floor and among the objects; origins moved off them a little, as
        // RayOrigins moves them, the rays aimed from the point itself, as Tracer::direct does.
        const Vec3 point{8 * u(rng) - 4, p % 2 ? 0.0 : 5 * u(rng), 8 * u(rng) - 4};
        const Vec3 origin = point + Vec3{1e-6 * u(rng), 1e-6, -1e-6 * u(rng)};
        ASSERT_TRUE(items_toward_light(w, point, length(origin - point), light, items));
        tally.kept += items.count;
        tally.offered += w.items.size();
        BlockerHint full_hint, culled_hint;
        for (int k = 0; k < 64; ++k) {
            const Vec3 target = light.position + u(rng) * light.edge_u + u(rng) * light.edge_v;
            const Ray ray{origin, normalize(target - point)};
            const double tmax = length(target - origin);
            const Color full = transmittance(w, ray, tmax, full_hint);
            const Color culled = transmittance(w, ray, tmax, culled_hint, items.item, items.count);
            ASSERT_EQ(full, culled) << "point " << p << ", ray " << k;
            tally.add(full);
        }
    }
    tally.expect_covered(1000);
}

// Rays that leave a sphere inward find, from the sphere, its box's neighbours and the planes,
// exactly what the full search finds: in a glass sphere holding a smaller sphere, crossed by
// a triangle and a polygon and cut by the floor, beside spheres and triangles that do not
// touch it; and in every sphere of the cluttered scene. Origins inside, just inside the
// surface (as offset_origin puts them) and in a sphere's box but outside it (the search then
// takes the whole world).
TEST(BundleCull, RaysFromInsideASphereFindExactlyWhatTheFullSearchFinds) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 1), s(-1, 1);
    Scene crowded;
    crowded.objects.push_back(Sphere{{0, 1, 0}, 1});
    crowded.objects.push_back(Sphere{{0.3, 1.1, 0}, 0.3});
    crowded.objects.push_back(
        Triangle{{Vec3{-2, 0.5, -0.2}, Vec3{2, 0.6, -0.1}, Vec3{0, 1.9, 0.3}}});
    crowded.objects.push_back(Polygon{
        {Vec3{-0.8, 0.2, -2}, Vec3{-0.6, 0.2, 2}, Vec3{-0.6, 1.8, 2}, Vec3{-0.8, 1.8, -2}}});
    crowded.objects.push_back(Plane{{0, 0.05, 0}, {0, 1, 0}});
    for (int i = 0; i < 6; ++i)
        crowded.objects.push_back(Sphere{{3.0 + i, 1, 2.0 * i - 5}, 0.5});
    crowded.objects.push_back(Triangle{{Vec3{-5, 0, 4}, Vec3{5, 0, 4}, Vec3{0, 4, 4}}});
    std::mt19937_64 scene_rng(7);
    std::size_t compared = 0, by_neighbours = 0, neighbour_hits = 0;
    for (const Scene& scene : {crowded, cluttered_scene(scene_rng)}) {
        const World world(scene);
        const WorldData& w = world.data();
        ASSERT_EQ(w.sphere_item.size(), w.spheres.size());
        for (std::size_t k = 0; k < w.spheres.size(); ++k) {
            const std::uint32_t item = w.sphere_item[k];
            const SphereShape& sphere = w.spheres[k];
            for (int r = 0; r < 600; ++r) {
                const Vec3 toward = normalize(Vec3{s(rng), s(rng), s(rng)});
                // Deep inside; just inside the surface; far outside, aimed at the sphere
                // (where others lie between); and in a corner of its box, outside it.
                const double depth = r % 4 == 0   ? u(rng)
                                     : r % 4 == 1 ? 1 - 1e-9 * u(rng)
                                                  : 2.5 + 3 * u(rng);
                const Vec3 corner{s(rng) < 0 ? -0.95 : 0.95, s(rng) < 0 ? -0.95 : 0.95,
                                  s(rng) < 0 ? -0.95 : 0.95};
                const Vec3 origin = r % 4 == 3 ? sphere.center + sphere.radius * corner
                                               : sphere.center + depth * sphere.radius * toward;
                const Vec3 dir = r % 4 == 2 ? normalize(sphere.center - origin)
                                            : normalize(Vec3{s(rng), s(rng), s(rng)});
                const Ray ray{origin, dir};
                Hit full, inside;
                const bool found_full = closest_hit(w, ray, full);
                const bool found_inside = closest_hit_from_inside(w, ray, item, inside);
                ASSERT_EQ(found_full, found_inside) << "sphere " << k << ", ray " << r;
                if (!found_full) continue;
                ASSERT_EQ(full.t, inside.t) << "sphere " << k << ", ray " << r;
                ASSERT_EQ(full.prim.bits, inside.prim.bits) << "sphere " << k << ", ray " << r;
                ++compared;
                if (depth < 1 && in_item_box(w, item, ray.origin)) {
                    ++by_neighbours;
                    neighbour_hits += full.prim.bits != w.items[item].bits;
                }
            }
        }
    }
    // The shortcut was taken, and found other items than the sphere itself.
    EXPECT_GT(by_neighbours, 3000u);
    EXPECT_GT(neighbour_hits, 100u);
    EXPECT_GT(compared, 5000u);
}

TEST(BundleCull, LightRaysThatGrazeAnItemKeepIt) {
    // A sphere that the pyramid's face from the point to the light's edge x = 1 just
    // touches, and one just beyond it.
    Scene s;
    s.objects.push_back(Sphere{{1 + 0.5, 5, 0}, 0.5 + 1e-9});
    s.objects.push_back(Sphere{{1 + 0.5 + 1e-3, 5, 0}, 0.5});
    const World world(s);
    const LightSource light = rect_light({-1, 10, -1}, {2, 0, 0}, {0, 0, 2});
    ItemList items;
    ASSERT_TRUE(items_toward_light(world.data(), {1, 0, 0}, 0, light, items));
    ASSERT_EQ(items.count, 1u);
    EXPECT_DOUBLE_EQ(world.data().spheres[world.data().items[items.item[0]].index()].center.x, 1.5);
}

TEST(BundleCull, LightNoCullWithoutAPyramidOrOnLargeWorlds) {
    Scene s;
    s.objects.push_back(Sphere{{0, 5, 0}, 1});
    const World small(s);
    const LightSource light = rect_light({-1, 10, -1}, {2, 0, 0}, {0, 0, 2});
    ItemList items;
    items.count = 3;
    // A point in the light's own plane.
    EXPECT_FALSE(items_toward_light(small.data(), {5, 10, 5}, 0, light, items));
    EXPECT_EQ(items.count, 0u);
    // More items than kCullMaxItems (blocks of four triangles): no boxes kept.
    Mesh grid;
    for (std::uint32_t i = 0; i <= 4 * kCullMaxItems; ++i) {
        grid.positions.push_back({static_cast<double>(i), 5, 3});
        grid.positions.push_back({i + 0.5, 5, 3});
        grid.positions.push_back({static_cast<double>(i), 5.5, 3});
        grid.triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
    }
    s.objects.push_back(grid);
    const World large(s);
    EXPECT_TRUE(large.data().item_bounds.empty());
    EXPECT_FALSE(items_toward_light(large.data(), {0, 0, 0}, 0, light, items));
}

TEST(BundleCull, CameraBlocksFindExactlyWhatTheFullSearchFinds) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    const World world(cluttered_scene(rng));
    const WorldData& w = world.data();
    std::size_t kept = 0, offered = 0, hits = 0, misses = 0;
    // Blocks of 4 x 4 rays from eyes around and inside the clutter, over all directions.
    for (int b = 0; b < 3000; ++b) {
        const Vec3 eye{12 * u(rng) - 6, 6 * u(rng), 12 * u(rng) - 6};
        const Vec3 at{8 * u(rng) - 4, 5 * u(rng), 8 * u(rng) - 4};
        const Vec3 forward = normalize(at - eye);
        const Vec3 right = normalize(cross(forward, {0, 1, 0}));
        const Vec3 up = cross(right, forward);
        const double spread = b % 2 ? 0.02 : 0.3;  // narrow and wide blocks
        Ray rays[16];
        for (int i = 0; i < 16; ++i) {
            const double x = (i % 4 + u(rng)) / 4 - 0.5, y = (i / 4 + u(rng)) / 4 - 0.5;
            rays[i] = {eye, normalize(forward + spread * (x * right + y * up))};
        }
        ItemList items;
        ASSERT_TRUE(items_along(w, rays, 16, items));
        kept += items.count;
        offered += w.items.size();
        Hit culled[16];
        bool found[16];
        closest_hits(w, rays, 16, culled, found);
        for (int i = 0; i < 16; ++i) {
            Hit full;
            ASSERT_EQ(closest_hit(w, rays[i], full), found[i]) << "block " << b << ", ray " << i;
            if (!found[i]) {
                ++misses;
                continue;
            }
            ++hits;
            ASSERT_EQ(full.t, culled[i].t) << "block " << b << ", ray " << i;
            ASSERT_EQ(full.prim.bits, culled[i].prim.bits);
            ASSERT_EQ(full.b1, culled[i].b1);
            ASSERT_EQ(full.b2, culled[i].b2);
        }
    }
    EXPECT_GT(hits, 5000u);
    EXPECT_GT(misses, 5000u);
    EXPECT_LT(kept * 2, offered);
}

TEST(BundleCull, CameraBlocksOnlyFromOneOriginAndWithinAPyramid) {
    Scene s;
    s.objects.push_back(Sphere{{0, 0, 5}, 1});
    const World world(s);
    Ray rays[4] = {{{0, 0, 0}, {0, 0, 1}},
                   {{0, 0, 0}, normalize(Vec3{0.1, 0, 1})},
                   {{0, 0, 0}, normalize(Vec3{0, 0.1, 1})},
                   {{0, 0, 0}, normalize(Vec3{0.1, 0.1, 1})}};
    ItemList items;
    ASSERT_TRUE(items_along(world.data(), rays, 4, items));
    EXPECT_EQ(items.count, 1u);
    // Turned away from the sphere: nothing to test.
    for (Ray& r : rays)
        r.dir = -r.dir;
    ASSERT_TRUE(items_along(world.data(), rays, 4, items));
    EXPECT_EQ(items.count, 0u);
    // Rays in opposite directions make no pyramid; nor do rays from two origins.
    rays[0].dir = -rays[0].dir;
    EXPECT_FALSE(items_along(world.data(), rays, 4, items));
    rays[0] = rays[1];
    rays[0].origin.x = 1e-12;
    EXPECT_FALSE(items_along(world.data(), rays, 4, items));
}

}  // namespace
}  // namespace tessera::detail
