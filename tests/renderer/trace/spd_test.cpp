// The SPD test procedure (spd_procedure) and the ray counts it gives for the SPD scenes,
// against the statistics published for them (scenes/spd/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <string>

#include "scene_files.h"
#include "tessera/nff.h"
#include "tessera/render.h"
#include "tessera/work_estimate.h"
#include "tessera/world.h"

namespace tessera {
namespace {

constexpr double kPi = 3.14159265358979323846;

double tan_half(double fov_degrees) {
    return std::tan(fov_degrees / 2 * kPi / 180);
}

TEST(Spd, AddsAPixelEachWayAndWidensTheFovByHalfAPixelOnEverySide) {
    Scene scene;
    scene.image = {640, 480};
    scene.camera.fov = 50;
    scene.render.max_depth = 12;
    scene.render.min_weight = 0.01;
    scene.render.samples = 16;
    scene.render.adaptive = AdaptiveSpec{};
    scene.render.seed = 7;
    const Scene spd = spd_procedure(scene);
    EXPECT_EQ(spd.image.width, 641);
    EXPECT_EQ(spd.image.height, 481);
    EXPECT_NEAR(tan_half(spd.camera.fov), tan_half(50) * 481 / 480, 1e-14);
    EXPECT_EQ(spd.render.max_depth, 4);  // five levels of rays, the eye ray the first
    EXPECT_EQ(spd.render.min_weight, 0);
    EXPECT_EQ(spd.render.samples, 1);
    EXPECT_FALSE(spd.render.adaptive.has_value());
    // Everything else is the scene's own.
    EXPECT_EQ(spd.render.seed, 7u);
    EXPECT_EQ(spd.camera.position, scene.camera.position);
}

TEST(Spd, NewPixelCentresLieOnTheOldPixelCorners) {
    // In units of the image plane at distance 1: the old image spans +-t vertically in H rows,
    // so its row corners are at t (1 - 2k / H); the new one spans +-t' in H + 1 rows, whose
    // centres are at t' (1 - (2k + 1) / (H + 1)).
    const int h = 512;
    Scene scene;
    scene.image = {h, h};
    scene.camera.fov = 45;
    const Scene spd = spd_procedure(scene);
    const double t = tan_half(45), t2 = tan_half(spd.camera.fov);
    for (const int k : {0, 1, 256, 511, 512}) {
        EXPECT_NEAR(t2 * (1 - (2.0 * k + 1) / (h + 1)), t * (1 - 2.0 * k / h), 1e-13) << k;
    }
}

TEST(Spd, AnImageOfOneRowBecomesTwo) {
    Scene scene;
    scene.image = {1, 1};
    scene.camera.fov = 90;
    const Scene spd = spd_procedure(scene);
    EXPECT_EQ(spd.image.width, 2);
    EXPECT_EQ(spd.image.height, 2);
    EXPECT_NEAR(tan_half(spd.camera.fov), 2.0, 1e-14);
}

TEST(Spd, ANffSceneGets513By513RaysThroughItsPixelCorners) {
    auto scene =
        parse_nff("v\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 512 512\n");
    ASSERT_TRUE(scene.has_value()) << scene.error().message;
    const Scene spd = spd_procedure(*scene);
    EXPECT_EQ(spd.image.width, 513);
    EXPECT_EQ(spd.image.height, 513);
    // The outermost pixel rows of the NFF image have their centres at +-angle/2, so its
    // outermost corners, where the outermost eye rays now go, are half a pixel beyond.
    const double centre_to_centre = tan_half(45);
    const double outermost_ray = tan_half(spd.camera.fov) * 512 / 513;
    EXPECT_NEAR(outermost_ray, centre_to_centre * 512 / 511, 1e-13);
}

struct Published {
    const char* name;
    std::uint64_t hits, reflected, refracted, shadow;
    // Largest relative difference allowed, per count: 0.1% where this tracer follows the SPD
    // procedure as the published counts were measured (docs/nff.md).
    double tolerance = 0.001;
    double refracted_tolerance = 0.001;
};

// Within `tolerance` of the published count (both zero counts as equal); any classical ray
// tracer lands within 10%.
void expect_close(const char* what, std::uint64_t measured, std::uint64_t published,
                  double tolerance) {
    const double m = static_cast<double>(measured), p = static_cast<double>(published);
    EXPECT_LE(std::abs(m - p), tolerance * p)
        << what << ": measured " << measured << ", published " << published;
}

RenderStats spd_stats(const char* name) {
    const std::string path = std::string(TESSERA_SCENES_DIR) + "/spd/" + name + ".nff";
    auto parsed = parse_nff(testing::read_file(path));
    if (!parsed.has_value()) {
        ADD_FAILURE() << path << ": " << parsed.error().message;
        return {};
    }
    RenderOptions options;
    options.threads = 2;
    return render(World(spd_procedure(std::move(parsed).value())), options).stats;
}

void check_published(const Published& published) {
    const RenderStats s = spd_stats(published.name);
    EXPECT_EQ(s.camera_rays, 513u * 513u);
    auto report = [&](const char* what, std::uint64_t measured, std::uint64_t expected,
                      double tolerance) {
        const double percent =
            100.0 * (static_cast<double>(measured) - expected) / (expected > 0 ? expected : 1);
        std::cout << published.name << " " << what << ": measured " << measured << ", published "
                  << expected << " (" << (percent >= 0 ? "+" : "") << percent << "%)\n";
        ::testing::Test::RecordProperty(std::string(what) + "_measured", std::to_string(measured));
        ::testing::Test::RecordProperty(std::string(what) + "_published", std::to_string(expected));
        expect_close(what, measured, expected, tolerance);
    };
    report("camera_hits", s.camera_hits, published.hits, published.tolerance);
    report("reflection_rays", s.reflection_rays, published.reflected, published.tolerance);
    report("refraction_rays", s.refraction_rays, published.refracted,
           published.refracted_tolerance);
    report("shadow_rays", s.shadow_rays, published.shadow, published.tolerance);
    std::cout << published.name << " triangles_dropped: " << s.triangles_dropped << ", " << s.ms
              << " ms\n";
}

TEST(Spd, BallsRayCountsMatchThePublishedOnes) {
    check_published({"balls", 263169, 175095, 0, 954368});
}

TEST(Spd, TeapotRayCountsMatchThePublishedOnes) {
    check_published({"teapot", 161120, 225248, 0, 407656});
}

// Gears: transparent polygonal solids of Ks 0. The SPD's rule 8 (a reflected ray at every
// hit on a transmitter) brings reflected and shadow rays within 0.1%. Refracted rays fall
// short by the hits under total internal reflection, which spawn none (its rule 9), while
// the published count evidently has one for them too (docs/nff.md): within 5%, not 0.1%.
TEST(Spd, GearsRayCountsMatchThePublishedOnes) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    // Three million rays, several seconds under a sanitizer: the counts are checked in
    // Release; Rule8ATransparentHit... checks the rule everywhere.
    GTEST_SKIP() << "Release only";
#endif
    check_published({"gears", 245086, 304643, 207564, 2246955, 0.001, 0.05});
}

// Rule 8 on its own: one level of child rays from a glass sphere of reflectivity 0 that fills
// the view. Every camera ray enters the glass (no total internal reflection from outside), so
// each spawns a refracted ray, and under spd_rays a reflected one too.
RenderStats glass_sphere_stats(bool spd_rays) {
    Scene scene;
    scene.image = {16, 16};
    scene.camera.fov = 12;
    Material glass;
    glass.transparency = 0.9;
    glass.ior = 1.5;
    scene.objects.push_back(Sphere{{0, 0, 0}, 1, glass});
    scene.lights.push_back(PointLight{{0, 5, -5}});
    scene.render.max_depth = 1;
    scene.render.min_weight = 0;
    scene.render.spd_rays = spd_rays;
    return render(World(std::move(scene))).stats;
}

TEST(Spd, Rule8ATransparentHitSpawnsAReflectedRayWhateverItsWeight) {
    const RenderStats spd = glass_sphere_stats(true);
    ASSERT_EQ(spd.camera_hits, 16u * 16u);
    EXPECT_EQ(spd.refraction_rays, spd.camera_hits);
    EXPECT_EQ(spd.reflection_rays, spd.camera_hits);
    // A normal render traces no reflected ray of weight 0.
    const RenderStats normal = glass_sphere_stats(false);
    EXPECT_EQ(normal.refraction_rays, normal.camera_hits);
    EXPECT_EQ(normal.reflection_rays, 0u);
}

TEST(Spd, TheWorkBoundCountsRule8sReflectedRays) {
    // Glass of reflectivity 0 alone: without rule 8 a hit has one child (refracted, or
    // reflected under total internal reflection); with it, two.
    Scene scene;
    scene.image = {16, 16};
    scene.camera.fov = 12;
    Material glass;
    glass.transparency = 0.9;
    glass.ior = 1.5;
    scene.objects.push_back(Sphere{{0, 0, 0}, 1, glass});
    scene.lights.push_back(PointLight{{0, 5, -5}});
    scene.render.max_depth = 4;
    scene.render.min_weight = 0;
    const double normal = worst_case_rays_per_sample(scene);
    scene.render.spd_rays = true;
    const double spd = worst_case_rays_per_sample(scene);
    EXPECT_EQ(normal, 2 * 5);                  // five levels of one hit and its shadow ray
    EXPECT_EQ(spd, 2 * (1 + 2 + 4 + 8 + 16));  // a binary tree of them
    const RenderStats s = render(World(std::move(scene))).stats;
    EXPECT_LE(static_cast<double>(s.rays()), spd * 16 * 16);
}

TEST(Spd, TheProcedureSetsRule8AndNormalRendersDoNot) {
    EXPECT_FALSE(RenderSettings{}.spd_rays);
    EXPECT_TRUE(spd_procedure(Scene{}).render.spd_rays);
}

}  // namespace
}  // namespace tessera
