// Every example scene parses and renders, with no NaN, and looks like its scene.
#include <gtest/gtest.h>

#include <cmath>

#include "scene_files.h"
#include "tessera/render.h"
#include "tessera/world.h"

namespace tessera {
namespace {

using testing::example_scene;

// Renders at a quarter of the size (same framing) to keep the suite quick.
RenderResult render_small(Scene scene) {
    scene.image.width /= 4;
    scene.image.height /= 4;
    return render(World(scene));
}

bool all_finite(const Image& image) {
    for (std::size_t i = 0; i < image.pixel_count() * 3; ++i) {
        if (!std::isfinite(image.data()[i])) return false;
    }
    return true;
}

TEST(Scenes, MinimalIsA640x480BlackImage) {
    const RenderResult r = render(World(example_scene("minimal")));
    ASSERT_EQ(r.image.width(), 640);
    ASSERT_EQ(r.image.height(), 480);
    for (std::size_t i = 0; i < r.image.pixel_count() * 3; ++i)
        ASSERT_EQ(r.image.data()[i], 0.0f);
    EXPECT_EQ(r.stats.camera_rays, 640u * 480);
    EXPECT_EQ(r.stats.camera_hits, 0u);
}

class EveryScene : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryScene, RendersWithoutNaNAndShowsItsSky) {
    const Scene scene = example_scene(GetParam());
    const RenderResult r = render_small(scene);
    EXPECT_TRUE(all_finite(r.image));
    EXPECT_GT(r.stats.camera_hits, 0u);
    EXPECT_GT(r.stats.shadow_rays, 0u);
    // The top-left corner looks into the sky in every example: exactly the background.
    const Color sky = r.image.at(0, 0);
    const Color bg = scene.render.background;
    EXPECT_EQ(sky.x, static_cast<float>(bg.x));
    EXPECT_EQ(sky.y, static_cast<float>(bg.y));
    EXPECT_EQ(sky.z, static_cast<float>(bg.z));
}

INSTANTIATE_TEST_SUITE_P(Examples, EveryScene,
                         ::testing::Values("whitted", "glass", "soft-shadows", "mesh-obj",
                                           "seed-classic"),
                         [](const auto& test_info) {
                             std::string n = test_info.param;
                             for (char& c : n)
                                 c = c == '-' ? '_' : c;
                             return n;
                         });

TEST(Scenes, WhittedShowsReflectionAndRefraction) {
    const RenderResult r = render_small(example_scene("whitted"));
    EXPECT_GT(r.stats.reflection_rays, 0u);
    EXPECT_GT(r.stats.refraction_rays, 0u);
}

}  // namespace
}  // namespace tessera
