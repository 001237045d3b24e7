// A point light over a diffuse plane: each pixel's value is intensity * diffuse * colour * N.L,
// the exact cosine falloff (no distance fall-off in this model), to the precision of the
// float image, at every pixel of a render through the whole library.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tessera/render.h"
#include "tessera/world.h"
#include "world/camera.h"

namespace tessera {
namespace {

TEST(PointLightFalloff, ExactCosineAtEveryPixel) {
    Scene s;
    s.image = {32, 24};
    s.camera.position = {0.3, 4, -2};
    s.camera.look_at = {0.5, 0, 1};
    s.camera.fov = 70;
    const Vec3 light{-1.2, 2.5, 0.7};
    const Color color{0.9, 0.6, 0.3};
    const double intensity = 0.85, diffuse = 0.7;
    s.lights.push_back(PointLight{light, {1, 1, 1}, intensity});
    Material m;
    m.color = color;
    m.diffuse = diffuse;
    s.objects.push_back(tessera::Plane{{0, 0, 0}, {0, 1, 0}, m});
    const World world(s);
    const RenderResult r = render(world, RenderOptions{});

    // The same pixel-centre rays as the renderer's camera, met with the plane y = 0 by hand.
    const detail::Camera camera(s.camera, s.image);
    double lowest = 1, highest = 0;
    for (int j = 0; j < s.image.height; ++j) {
        for (int i = 0; i < s.image.width; ++i) {
            const auto ray = camera.ray(i + 0.5, j + 0.5);
            ASSERT_LT(ray.dir.y, 0) << "every pixel should see the plane";
            const Vec3 p = ray.origin + (-ray.origin.y / ray.dir.y) * ray.dir;
            const double cosine = light.y / length(light - p);  // N = (0, 1, 0)
            const Color want = intensity * diffuse * cosine * color;
            const Color got = r.image.at(i, j);
            // A float keeps 24 bits: the image can be no closer than half an ulp of the value,
            // and the double arithmetic before it adds far less.
            const double eps = std::numeric_limits<float>::epsilon();
            EXPECT_NEAR(got.x, want.x, eps * want.x) << i << "," << j;
            EXPECT_NEAR(got.y, want.y, eps * want.y) << i << "," << j;
            EXPECT_NEAR(got.z, want.z, eps * want.z) << i << "," << j;
            lowest = std::min(lowest, cosine);
            highest = std::max(highest, cosine);
        }
    }
    EXPECT_GT(highest - lowest, 0.3);  // the pixels span the falloff, not one value of it
}

}  // namespace
}  // namespace tessera
