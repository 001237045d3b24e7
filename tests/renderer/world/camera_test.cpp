// The camera of the scene format: vertical field of view, pixel centres, image orientation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "world/camera.h"

namespace tessera::detail {
namespace {

TEST(Camera, CentreOfTheImageLooksAtLookAt) {
    const Camera cam({{1, 2, 3}, {1, 2, 10}, {0, 1, 0}, 60}, {101, 51});
    const Ray r = cam.ray(50.5, 25.5);
    EXPECT_EQ(r.origin, (Vec3{1, 2, 3}));
    EXPECT_NEAR(r.dir.x, 0, 1e-15);
    EXPECT_NEAR(r.dir.y, 0, 1e-15);
    EXPECT_NEAR(r.dir.z, 1, 1e-15);
}

TEST(Camera, VerticalFieldOfViewSpansTheImageHeight) {
    const Camera cam({{0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 90}, {200, 100});
    // Top edge of the image at 45 degrees up, bottom at 45 down; the sides at atan(2).
    const Ray top = cam.ray(100, 0), bottom = cam.ray(100, 100), right = cam.ray(200, 50);
    EXPECT_NEAR(std::atan2(top.dir.y, -top.dir.z), std::numbers::pi / 4, 1e-14);
    EXPECT_NEAR(std::atan2(bottom.dir.y, -bottom.dir.z), -std::numbers::pi / 4, 1e-14);
    EXPECT_NEAR(std::atan2(right.dir.x, -right.dir.z), std::atan(2.0), 1e-14);
}

TEST(Camera, LookingDownMinusZPlusXRunsRight) {
    const Camera cam({{0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 60}, {10, 10});
    EXPECT_GT(cam.ray(9.5, 5).dir.x, 0);
    EXPECT_LT(cam.ray(0.5, 5).dir.x, 0);
    EXPECT_GT(cam.ray(5, 0.5).dir.y, 0);  // row 0 is the top
}

TEST(Camera, ClassicTutorialCameraHasUnitPixelPitchAtZZero) {
    // Eye at z = -256, image plane z = 0, fov = 2 atan(height / 512): pixel (i, j) centre is
    // at (i + 0.5 - w/2, h/2 - j - 0.5, 0).
    const int w = 640, h = 480;
    const double fov = 2 * std::atan(h / 512.0) * 180 / std::numbers::pi;
    const Camera cam({{0, 0, -256}, {0, 0, 0}, {0, 1, 0}, fov}, {w, h});
    for (auto [i, j] : {std::pair{0, 0}, {639, 479}, {320, 240}, {17, 400}}) {
        const Ray r = cam.ray(i + 0.5, j + 0.5);
        const double t = 256 / r.dir.z;
        // The tutorial's camera looks down +z, so its image's right is -x in our convention.
        EXPECT_NEAR(r.origin.x + t * r.dir.x, -(i + 0.5 - w / 2.0), 1e-9);
        EXPECT_NEAR(r.origin.y + t * r.dir.y, h / 2.0 - j - 0.5, 1e-9);
    }
}

}  // namespace
}  // namespace tessera::detail
