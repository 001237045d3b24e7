// Adaptive area lights: a grid of probe rays first, all the samples only where the probes
// disagree. Where the light is fully seen or fully hidden the colour is exactly the
// non-adaptive one, for the probe rays' cost; in a penumbra it is exactly the non-adaptive one
// too, for the probes plus every sample.
#include <gtest/gtest.h>

#include "tessera/world.h"
#include "trace/shading.h"

namespace tessera::detail {
namespace {

constexpr int kSamples = 64;

// A floor under a 2 x 2 light at height 4 over [-1, 1] x [-1, 1], and an opaque square at
// height 2 over x in [-3, 0.3] (all z): points far in -x are in its full shadow, far in +x fully
// lit, near x = 0.3 in its penumbra.
Scene scene(std::optional<int> adaptive) {
    Scene s;
    s.ambient = {0.1, 0.1, 0.1};
    s.objects.push_back(tessera::Plane{{0, 0, 0}, {0, 1, 0}, {}});
    s.objects.push_back(tessera::Polygon{{{-3, 2, -3}, {-3, 2, 3}, {0.3, 2, 3}, {0.3, 2, -3}}, {}});
    RectLight light;
    light.corner = {-1, 4, -1};
    light.edge_u = {2, 0, 0};
    light.edge_v = {0, 0, 2};
    light.samples = kSamples;
    light.adaptive = adaptive;
    s.lights.push_back(light);
    return s;
}

struct Shaded {
    Color color;
    std::uint64_t shadow_rays;
};

Shaded shade_floor_at(const Scene& s, double x) {
    const World world(s);
    RenderStats stats;
    Tracer tracer(world.data(), stats);
    // From just above the floor, so that the blocker is not in the camera ray's way.
    const Color c = tracer.trace_camera({{x, 1, 0}, {0, -1, 0}}, 99);
    return {c, stats.shadow_rays};
}

TEST(AdaptiveLight, FullyLitTakesOnlyTheProbes) {
    for (int level : {0, 1, 2}) {
        const Shaded fixed = shade_floor_at(scene(std::nullopt), 4);
        const Shaded adaptive = shade_floor_at(scene(level), 4);
        const std::uint64_t side = (1u << level) + 1;
        EXPECT_EQ(fixed.shadow_rays, kSamples);
        EXPECT_EQ(adaptive.shadow_rays, side * side) << level;
        EXPECT_EQ(adaptive.color, fixed.color) << level;
        EXPECT_GT(adaptive.color.x, 0.2);  // lit, not only ambient
    }
}

TEST(AdaptiveLight, FullyHiddenTakesOnlyTheProbes) {
    const Shaded fixed = shade_floor_at(scene(std::nullopt), -2);
    const Shaded adaptive = shade_floor_at(scene(1), -2);
    EXPECT_EQ(adaptive.shadow_rays, 9u);
    EXPECT_EQ(adaptive.color, fixed.color);
    EXPECT_EQ(adaptive.color, (Color{0.1, 0.1, 0.1}));  // ambient only
}

TEST(AdaptiveLight, PenumbraTakesEverySample) {
    // Under the blocker's edge at x = 0.3 the line to the light's x = -1 edge is hidden and to
    // its x = +1 edge is not: the probes disagree.
    const Shaded fixed = shade_floor_at(scene(std::nullopt), 0.3);
    const Shaded adaptive = shade_floor_at(scene(1), 0.3);
    EXPECT_EQ(adaptive.shadow_rays, 9u + kSamples);
    EXPECT_EQ(adaptive.color, fixed.color);
    EXPECT_GT(fixed.color.x, 0.1);
    EXPECT_LT(fixed.color.x, shade_floor_at(scene(std::nullopt), 4).color.x);
}

TEST(AdaptiveLight, LightPartlyBelowTheHorizonTakesEverySample) {
    // A light standing on the floor's plane: its lower edge is level with the receiver.
    Scene s = scene(1);
    auto& light = std::get<RectLight>(s.lights[0]);
    light.corner = {2, 0, -1};
    light.edge_u = {0, 2, 0};
    s.objects.pop_back();  // no blocker
    const Shaded adaptive = shade_floor_at(s, 0);
    EXPECT_EQ(adaptive.shadow_rays, static_cast<std::uint64_t>(kSamples));
}

TEST(AdaptiveLight, NoProbesWhereTheyWouldNotBeFewerThanTheSamples) {
    Scene s = scene(2);  // 25 probes
    std::get<RectLight>(s.lights[0]).samples = 16;
    EXPECT_EQ(shade_floor_at(s, 4).shadow_rays, 16u);
}

}  // namespace
}  // namespace tessera::detail
