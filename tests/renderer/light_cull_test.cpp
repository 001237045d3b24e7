// The light cull (light_cull.h): shadow rays toward an area light that test only the culled
// items get exactly the answer of the full search, and the cull does drop items.
#include <gtest/gtest.h>

#include <random>

#include "cluttered_scene.h"
#include "intersect.h"
#include "light_cull.h"
#include "tessera/world.h"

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

TEST(LightCull, CulledRaysFindExactlyWhatTheFullSearchFinds) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    const World world(cluttered_scene(rng));
    const WorldData& w = world.data();
    ASSERT_FALSE(w.item_bounds.empty());
    const LightSource light = rect_light({-3, 7, -3}, {6, 0, 0}, {0, 0.5, 6});
    std::vector<std::uint32_t> items;
    std::size_t kept = 0, offered = 0, blocked = 0, tinted = 0, clear = 0;
    for (int p = 0; p < 2000; ++p) {
        // Points on the floor and among the objects; origins moved off them a little, as
        // RayOrigins moves them, the rays aimed from the point itself, as Tracer::direct does.
        const Vec3 point{8 * u(rng) - 4, p % 2 ? 0.0 : 5 * u(rng), 8 * u(rng) - 4};
        const Vec3 origin = point + Vec3{1e-6 * u(rng), 1e-6, -1e-6 * u(rng)};
        ASSERT_TRUE(items_toward_light(w, point, length(origin - point), light, items));
        kept += items.size();
        offered += w.items.size();
        BlockerHint full_hint, culled_hint;
        for (int k = 0; k < 64; ++k) {
            const Vec3 target = light.position + u(rng) * light.edge_u + u(rng) * light.edge_v;
            const Ray ray{origin, normalize(target - point)};
            const double tmax = length(target - origin);
            const Color full = transmittance(w, ray, tmax, full_hint);
            const Color culled =
                transmittance(w, ray, tmax, culled_hint, items.data(), items.size());
            ASSERT_EQ(full, culled) << "point " << p << ", ray " << k;
            if (full == Color{0, 0, 0}) {
                ++blocked;
            } else if (full == Color{1, 1, 1}) {
                ++clear;
            } else {
                ++tinted;
            }
        }
    }
    // The comparison covered rays of all three kinds, and the cull dropped most items.
    EXPECT_GT(blocked, 1000u);
    EXPECT_GT(tinted, 1000u);
    EXPECT_GT(clear, 1000u);
    EXPECT_LT(kept * 2, offered);
}

TEST(LightCull, RaysThatGrazeAnItemKeepIt) {
    // A sphere that the pyramid's face from the point to the light's edge x = 1 just
    // touches, and one just beyond it.
    Scene s;
    s.objects.push_back(Sphere{{1 + 0.5, 5, 0}, 0.5 + 1e-9});
    s.objects.push_back(Sphere{{1 + 0.5 + 1e-3, 5, 0}, 0.5});
    const World world(s);
    const LightSource light = rect_light({-1, 10, -1}, {2, 0, 0}, {0, 0, 2});
    std::vector<std::uint32_t> items;
    ASSERT_TRUE(items_toward_light(world.data(), {1, 0, 0}, 0, light, items));
    ASSERT_EQ(items.size(), 1u);
    EXPECT_DOUBLE_EQ(world.data().spheres[world.data().items[items[0]].index()].center.x, 1.5);
}

TEST(LightCull, NoCullWithoutAPyramidOrOnLargeWorlds) {
    Scene s;
    s.objects.push_back(Sphere{{0, 5, 0}, 1});
    const World small(s);
    const LightSource light = rect_light({-1, 10, -1}, {2, 0, 0}, {0, 0, 2});
    std::vector<std::uint32_t> items{1, 2, 3};
    // A point in the light's own plane.
    EXPECT_FALSE(items_toward_light(small.data(), {5, 10, 5}, 0, light, items));
    EXPECT_TRUE(items.empty());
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

}  // namespace
}  // namespace tessera::detail
