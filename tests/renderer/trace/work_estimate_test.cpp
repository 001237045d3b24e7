// worst_case_rays(): exact on trees worked by hand, about 2^31 rays a sample on the scene of
// parallel mirrors, and never below what a render traces, on the example scenes, the SPD
// scenes and random ones.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <string>

#include "scene_files.h"
#include "tessera/nff.h"
#include "tessera/render.h"
#include "tessera/work_estimate.h"
#include "tessera/world.h"

namespace tessera {
namespace {

// A sphere in front of the camera, of the given material, and `lights` point lights.
Scene one_sphere(const Material& m, int max_depth, double min_weight, int lights = 0) {
    Scene s;
    s.image = {4, 4};
    s.render.max_depth = max_depth;
    s.render.min_weight = min_weight;
    s.objects = {Sphere{{0, 0, 0}, 1, m}};
    for (int i = 0; i < lights; ++i)
        s.lights.push_back(PointLight{{0, 5, -5}});
    return s;
}

Material mat(double reflectivity, double transparency, double ior, double diffuse) {
    Material m;
    m.reflectivity = reflectivity;
    m.transparency = transparency;
    m.ior = ior;
    m.diffuse = diffuse;
    return m;
}

TEST(WorkEstimate, CameraRayAloneWithoutObjects) {
    Scene s;
    s.lights = {PointLight{}};
    EXPECT_EQ(worst_case_rays_per_sample(s), 1);
    EXPECT_EQ(worst_case_rays(s, 640 * 480), 640.0 * 480);
}

TEST(WorkEstimate, MatteSurfaceIsOneRayAndItsShadowRays) {
    Scene s = one_sphere(Material{}, 5, 0.001);
    s.lights = {PointLight{}, RectLight{{0, 4, 0}, {1, 0, 0}, {0, 0, 1}, {1, 1, 1}, 1, 16, {}},
                RectLight{{0, 4, 0}, {1, 0, 0}, {0, 0, 1}, {1, 1, 1}, 1, 36, 1},  // 9 probes
                RectLight{{0, 4, 0}, {1, 0, 0}, {0, 0, 1}, {1, 1, 1}, 1, 9, 1}};  // no probes
    EXPECT_EQ(worst_case_rays_per_sample(s), 1 + 1 + 16 + (36 + 9) + 9);
}

TEST(WorkEstimate, UnlitMaterialsTraceNoShadowRays) {
    EXPECT_EQ(worst_case_rays_per_sample(one_sphere(mat(0, 0, 1, 0), 5, 0.001, 3)), 1);
    EXPECT_EQ(worst_case_rays_per_sample(one_sphere(mat(0, 0, 1, 1), 5, 0.001, 3)), 4);
}

TEST(WorkEstimate, MirrorChainStopsAtTheWeightCutOff) {
    // Weights 1, 0.5, 0.25: the third ray is under 0.3. Two nodes of 1 + 1 shadow ray.
    EXPECT_EQ(worst_case_rays_per_sample(one_sphere(mat(0.5, 0, 1, 1), 9, 0.3, 1)), 4);
    // Weights 1, 0.5, 0.25, 0.125 down to max_depth 3: four nodes.
    EXPECT_EQ(worst_case_rays_per_sample(one_sphere(mat(0.5, 0, 1, 1), 3, 0.1, 1)), 8);
    // A child of exactly min_weight is traced (weight * r >= min_weight).
    EXPECT_EQ(worst_case_rays_per_sample(one_sphere(mat(0.5, 0, 1, 0), 9, 0.25)), 3);
}

TEST(WorkEstimate, TotalInternalReflectionCanOutweighTheSplit) {
    // r 0.2, t 0.7, ior 1.5, min_weight 0.6, depth 3, no shadow rays. From weight 1 the split
    // spawns only the refraction at 0.7 (2 rays: it spawns only TIR, at 0.63); TIR at 0.9
    // gives 3 (its split spawns one ray at 0.63, its TIR two, at 0.81 and 0.729). So
    // 1 + max(2, 3) = 4 rays.
    EXPECT_EQ(worst_case_rays_per_sample(one_sphere(mat(0.2, 0.7, 1.5, 0), 3, 0.6)), 4);
    // At ior 1 there is no TIR: only the refraction at 0.7.
    EXPECT_EQ(worst_case_rays_per_sample(one_sphere(mat(0.2, 0.7, 1, 0), 3, 0.6)), 2);
}

TEST(WorkEstimate, FullBinaryTreeWithoutCutOff) {
    // Every node spawns both children to depth d: 2^(d + 1) - 1 nodes.
    EXPECT_EQ(worst_case_rays_per_sample(one_sphere(mat(1, 1, 1, 0), 10, 0)), 2047);
    EXPECT_EQ(worst_case_rays_per_sample(one_sphere(mat(0.5, 0.5, 1, 1), 10, 0, 2)), 3 * 2047);
}

TEST(WorkEstimate, SamplesPerPixel) {
    Scene s = one_sphere(Material{}, 5, 0.001, 1);
    s.render.samples = 4;
    EXPECT_EQ(worst_case_rays(s, 100), 100 * 4 * 2);
    // Adaptive: max_samples, and the neighbours' first batches of a one-pixel tile.
    s.render.adaptive = AdaptiveSpec{0.01, 64};
    EXPECT_EQ(worst_case_rays(s, 100), 100 * (64 + 8 * 4) * 2);
}

TEST(WorkEstimate, ParallelMirrorsGrowTwoToTheDepthRays) {
    const Scene s =
        testing::read_scene(std::string(TESSERA_RENDERER_DATA_DIR) + "/exponential-ray-tree.json");
    EXPECT_EQ(worst_case_rays(s, 1), std::ldexp(1.0, 31) - 1);  // unlit: no shadow rays
    Scene lit = s;
    lit.materials["ghost"].diffuse = 1;
    EXPECT_EQ(worst_case_rays(lit, 1), (std::ldexp(1.0, 31) - 1) * (1 + lit.lights.size()));
    // Deeper than 2^64 rays: still a number, and no 2^1000 steps to count it.
    lit.render.max_depth = 1000;
    EXPECT_GT(worst_case_rays(lit, 1), 1e300);
    lit.render.min_weight = 0.5;  // factors of 1: the cut-off never cuts
    EXPECT_GT(worst_case_rays(lit, 1), 1e300);
}

TEST(WorkEstimate, DeepScenesAreCountedQuickly) {
    // Factors that cut slowly and TIR that never cuts: many (refractions, reflections, TIR)
    // counts, or the bound without the cut-off.
    Scene s = one_sphere(mat(0.99, 0.99, 1.5, 1), 1000, 1e-3, 1);
    const auto start = std::chrono::steady_clock::now();
    EXPECT_GT(worst_case_rays(s, 1), 1e100);
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

// A render's rays against the estimate for its region.
void expect_bounded(const Scene& scene, const Region& region, const std::string& name) {
    const World world(scene);
    RenderOptions o;
    o.region = region;
    o.threads = 2;
    o.tile_size = 16;
    const RenderResult r = render(world, o);
    const double estimate =
        worst_case_rays(scene, static_cast<std::uint64_t>(region.width) * region.height);
    EXPECT_LE(static_cast<double>(r.stats.rays()), estimate) << name;
}

TEST(WorkEstimate, BoundsTheExampleScenes) {
    for (const char* name :
         {"glass", "mesh-obj", "minimal", "seed-classic", "soft-shadows", "whitted"}) {
        const Scene s = testing::example_scene(name);
        const Region middle{s.image.width / 2 - 24, s.image.height / 2 - 16, 48, 32};
        expect_bounded(s, middle, name);
        std::cout << name << " " << s.image.width << "x" << s.image.height << ": "
                  << worst_case_rays_per_sample(s) << " rays a sample at most, "
                  << worst_case_rays(s, static_cast<std::uint64_t>(s.image.width) * s.image.height)
                  << " the image\n";
    }
}

TEST(WorkEstimate, SpdScenesAreModest) {
    for (const char* name : {"balls", "teapot"}) {
        const std::string path = std::string(TESSERA_SCENES_DIR) + "/spd/" + name + ".nff";
        auto parsed = parse_scene_text(testing::read_file(path), path);
        ASSERT_TRUE(parsed.has_value()) << name;
        const Scene s = spd_procedure(std::move(parsed).value());
        expect_bounded(s, {200, 200, 40, 40}, name);
        // Depth 5 of reflections only: five nodes, each a ray and one per light.
        const double lights = static_cast<double>(s.lights.size());
        EXPECT_LE(worst_case_rays_per_sample(s), 5 * (1 + lights)) << name;
        std::cout << name << " (SPD) " << s.image.width << "x" << s.image.height << ": "
                  << worst_case_rays_per_sample(s) << " rays a sample at most, "
                  << worst_case_rays(s, static_cast<std::uint64_t>(s.image.width) * s.image.height)
                  << " the image\n";
    }
}

// Random small scenes of glass, mirrors and lights, inside a glass sphere (so that rays meet
// something, and TIR happens), rendered whole.
TEST(WorkEstimate, BoundsRandomScenes) {
    std::mt19937_64 rng(18);
    std::uniform_real_distribution<double> u(0, 1);
    for (int n = 0; n < 40; ++n) {
        Scene s;
        s.image = {12, 9};
        s.camera.position = {0, 0, -3};
        s.render.max_depth = static_cast<int>(u(rng) * 8);
        const double cut_offs[] = {0, 1e-3, 0.05, 0.3};
        s.render.min_weight = cut_offs[n % 4];
        s.render.samples = 1 + n % 3;
        if (n % 5 == 0) s.render.adaptive = AdaptiveSpec{0.001, 6};
        const auto random_material = [&] {
            const double iors[] = {1, 1.5, 0.7};
            return mat(u(rng) * 1.1, u(rng) < 0.6 ? u(rng) : 0, iors[rng() % 3],
                       u(rng) < 0.5 ? 0 : 0.8);
        };
        const auto add_sphere = [&](const Vec3& center, double radius) {
            Sphere sphere;
            sphere.center = center;
            sphere.radius = radius;
            sphere.material = random_material();
            s.objects.push_back(std::move(sphere));
        };
        add_sphere({0, 0, 0}, 6);
        for (int k = 0; k < 4; ++k)
            add_sphere({u(rng) * 4 - 2, u(rng) * 4 - 2, u(rng) * 4 - 1}, 0.3 + u(rng));
        Plane floor;
        floor.point = {0, -2, 0};
        floor.material = random_material();
        s.objects.push_back(std::move(floor));
        s.lights.push_back(PointLight{{1, 3, -2}});
        if (n % 2) {
            RectLight r{{-1, 3, 0}, {1, 0, 0}, {0, 0, 1}, {1, 1, 1}, 1, 4 + n % 7, {}};
            if (n % 4 == 1) r.adaptive = 0;
            s.lights.push_back(r);
        }
        expect_bounded(s, {0, 0, 12, 9}, "random scene " + std::to_string(n));
    }
}

}  // namespace
}  // namespace tessera
