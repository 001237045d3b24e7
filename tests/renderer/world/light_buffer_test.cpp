// The light buffer (light_buffer.h): a point light's shadow rays that test only their cell's
// items get exactly the answer of the full search, and the cells do drop items.
#include <gtest/gtest.h>

#include <random>

#include "cluttered_scene.h"
#include "tessera/world.h"
#include "trace/intersect.h"
#include "world/bundle_cull.h"
#include "world/light_buffer.h"

namespace tessera::detail {
namespace {

TEST(LightBuffer, CellsFindExactlyWhatTheFullSearchFinds) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    const World world(cluttered_scene(rng));
    const WorldData& w = world.data();
    ASSERT_FALSE(w.item_bounds.empty());
    CullTally tally;
    // Lights above the objects, among them, and inside one's box (near: in every cell).
    const Vec3 sphere = w.spheres[0].center;
    for (const Vec3& light_at :
         {Vec3{-2, 9, 1}, Vec3{0.3, 2.6, -0.2}, Vec3{3, 1, 3}, sphere + Vec3{1e-3, 0, 0}}) {
        const LightBuffer buffer(light_at, w.item_bounds);
        for (int p = 0; p < 20000; ++p) {
            // Points on the floor and among the objects, origins moved off them a little,
            // as RayOrigins moves them; the ray aimed from the point itself.
            const Vec3 point{10 * u(rng) - 5, p % 2 ? 0.0 : 5 * u(rng), 10 * u(rng) - 5};
            const Vec3 origin = point + Vec3{1e-9 * u(rng), 1e-9, -1e-9 * u(rng)};
            std::uint64_t mask;
            ASSERT_TRUE(buffer.candidates(point, length(origin - point), mask));
            ItemList items;
            items_of(mask, items);
            tally.kept += items.count;
            tally.offered += w.items.size();
            const Ray ray{origin, normalize(light_at - point)};
            const double tmax = length(light_at - origin);
            BlockerHint full_hint, cell_hint;
            const Color full = transmittance(w, ray, tmax, full_hint);
            ASSERT_EQ(full, transmittance(w, ray, tmax, cell_hint, items.item, items.count))
                << "light " << light_at.x << " " << light_at.y << " " << light_at.z << ", point "
                << p;
            tally.add(full);
        }
    }
    tally.expect_covered(500);
}

TEST(LightBuffer, RaysPastAnEdgeOfACellKeepTheItem) {
    // Seen from the light, the small sphere lies just across the line between two cells
    // (and two faces: the diagonal x = y); points on both sides of it, and exactly on it,
    // must have it.
    Scene s;
    s.objects.push_back(Sphere{{5, 5, 0.5}, 0.01});
    s.objects.push_back(Sphere{{-5, -5, -5}, 1});
    const World world(s);
    const LightBuffer buffer({0, 0, 0}, world.data().item_bounds);
    std::uint32_t small = 0;
    while (world.data().spheres[world.data().items[small].index()].radius != 0.01)
        ++small;
    for (const Vec3& beyond : {Vec3{10, 10, 1}, Vec3{10.019, 10, 1}, Vec3{10, 10.019, 1}}) {
        std::uint64_t mask;
        ASSERT_TRUE(buffer.candidates(beyond, 0, mask));
        EXPECT_TRUE(mask >> small & 1) << beyond.x << " " << beyond.y;
    }
    // And a point whose ray passes far from it does not.
    std::uint64_t mask;
    ASSERT_TRUE(buffer.candidates({10, -10, 1}, 0, mask));
    EXPECT_FALSE(mask >> small & 1);
}

TEST(LightBuffer, AnswersNothingWhereItCannot) {
    Scene s;
    s.objects.push_back(Sphere{{0, 5, 0}, 1});
    const World world(s);
    const LightBuffer buffer({0, 10, 0}, world.data().item_bounds);
    std::uint64_t mask;
    EXPECT_TRUE(buffer.candidates({0, 0, 0}, 1e-12, mask));
    // An origin so far off its point that its ray could stray out of the cell.
    EXPECT_FALSE(buffer.candidates({0, 0, 0}, 1e-3, mask));
    EXPECT_FALSE(LightBuffer().candidates({0, 0, 0}, 0, mask));
    // Area lights have none.
    Scene with_rect = s;
    with_rect.lights.push_back(RectLight{{-1, 10, -1}, {2, 0, 0}, {0, 0, 2}});
    EXPECT_FALSE(World(with_rect).data().light_buffers[0].candidates({0, 0, 0}, 0, mask));
    // Nor do point lights past the first kMaxLights.
    Scene many = s;
    for (std::size_t i = 0; i <= LightBuffer::kMaxLights; ++i)
        many.lights.push_back(PointLight{{static_cast<double>(i), 10, 0}});
    const World crowded(many);
    EXPECT_TRUE(
        crowded.data().light_buffers[LightBuffer::kMaxLights - 1].candidates({0, 0, 0}, 0, mask));
    EXPECT_FALSE(
        crowded.data().light_buffers[LightBuffer::kMaxLights].candidates({0, 0, 0}, 0, mask));
}

}  // namespace
}  // namespace tessera::detail
