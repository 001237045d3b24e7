// The SPD test procedure (spd_procedure) and the ray counts it gives for the two SPD scenes,
// against the statistics published for them (scenes/spd/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <string>

#include "scene_files.h"
#include "tessera/nff.h"
#include "tessera/render.h"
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
};

// Within 0.1% of the published count, as docs/nff.md and docs/performance.md claim (both zero
// counts as equal); any classical ray tracer lands within 10%, this one within 0.1%.
void expect_close(const char* what, std::uint64_t measured, std::uint64_t published) {
    const double m = static_cast<double>(measured), p = static_cast<double>(published);
    EXPECT_LE(std::abs(m - p), 0.001 * p)
        << what << ": measured " << measured << ", published " << published;
}

void check_published(const Published& published) {
    const std::string path = std::string(TESSERA_SCENES_DIR) + "/spd/" + published.name + ".nff";
    auto parsed = parse_nff(testing::read_file(path));
    ASSERT_TRUE(parsed.has_value()) << path << ": " << parsed.error().message;
    const World world(spd_procedure(std::move(parsed).value()));
    RenderOptions options;
    options.threads = 2;
    const RenderStats s = render(world, options).stats;
    EXPECT_EQ(s.camera_rays, 513u * 513u);
    auto report = [&](const char* what, std::uint64_t measured, std::uint64_t expected) {
        const double percent =
            100.0 * (static_cast<double>(measured) - expected) / (expected > 0 ? expected : 1);
        std::cout << published.name << " " << what << ": measured " << measured << ", published "
                  << expected << " (" << (percent >= 0 ? "+" : "") << percent << "%)\n";
        ::testing::Test::RecordProperty(std::string(what) + "_measured", std::to_string(measured));
        ::testing::Test::RecordProperty(std::string(what) + "_published", std::to_string(expected));
        expect_close(what, measured, expected);
    };
    report("camera_hits", s.camera_hits, published.hits);
    report("reflection_rays", s.reflection_rays, published.reflected);
    report("refraction_rays", s.refraction_rays, published.refracted);
    report("shadow_rays", s.shadow_rays, published.shadow);
    std::cout << published.name << " triangles_dropped: " << s.triangles_dropped << ", " << s.ms
              << " ms\n";
}

TEST(Spd, BallsRayCountsMatchThePublishedOnes) {
    check_published({"balls", 263169, 175095, 0, 954368});
}

TEST(Spd, TeapotRayCountsMatchThePublishedOnes) {
    check_published({"teapot", 161120, 225248, 0, 407656});
}

}  // namespace
}  // namespace tessera
