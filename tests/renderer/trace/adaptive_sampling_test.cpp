// Adaptive sampling spends its samples where they lower the image's error most: on the soft
// shadows it beats a fixed count of the same number of samples, and it spends nothing beyond
// the first batch where there is nothing to gain.
#include <gtest/gtest.h>

#include <cmath>

#include "scene_files.h"
#include "tessera/render.h"
#include "tessera/world.h"

namespace tessera {
namespace {

Scene soft_shadows(int samples) {
    Scene s = testing::example_scene("soft-shadows");
    s.image = {96, 72};
    s.render.samples = samples;
    s.render.sampler = SamplerKind::sobol;
    for (Light& l : s.lights)
        std::get<RectLight>(l).samples = 4;
    return s;
}

double rmse(const Image& a, const Image& b) {
    double squares = 0;
    for (int y = 0; y < a.height(); ++y) {
        for (int x = 0; x < a.width(); ++x) {
            const Color d = a.at(x, y) - b.at(x, y);
            squares += d.x * d.x + d.y * d.y + d.z * d.z;
        }
    }
    return std::sqrt(squares / (3.0 * a.width() * a.height()));
}

TEST(AdaptiveSampling, BeatsAFixedCountOfAsManySamples) {
    Scene reference_scene = soft_shadows(1024);
    reference_scene.render.seed = 77;  // its noise independent of the others'
    const Image reference = render(World(reference_scene)).image;

    Scene adaptive_scene = soft_shadows(4);
    adaptive_scene.render.adaptive = AdaptiveSpec{0.002, 1024};
    const RenderResult adaptive = render(World(adaptive_scene));
    const int pixels = 96 * 72;
    const int mean_count = static_cast<int>(std::lround(double(adaptive.stats.samples) / pixels));
    ASSERT_GT(mean_count, 8);  // it did refine
    const RenderResult fixed = render(World(soft_shadows(mean_count)));

    const double e_adaptive = rmse(adaptive.image, reference);
    const double e_fixed = rmse(fixed.image, reference);
    std::printf("%d samples a pixel on average: RMSE adaptive %.3g, fixed %.3g\n", mean_count,
                e_adaptive, e_fixed);
    EXPECT_LT(e_adaptive, 0.8 * e_fixed);
}

TEST(AdaptiveSampling, TakesOnlyTheFirstBatchWhereNothingVaries) {
    // The camera sees only the sky: with the smallest threshold every pixel still stops
    // after its first batch, as with one no pixel could ever exceed (the samples counted
    // include each tile's ring of neighbours' first batches, the same for both).
    Scene s = soft_shadows(4);
    s.camera.look_at = {0, 10, -8};
    s.camera.position = {0, 9, -8.5};
    s.render.adaptive = AdaptiveSpec{1e-300, 256};
    const RenderResult strict = render(World(s));
    s.render.adaptive = AdaptiveSpec{1e300, 256};
    const RenderResult lax = render(World(s));
    EXPECT_EQ(strict.stats.camera_hits, 0u);
    EXPECT_EQ(strict.stats.samples, lax.stats.samples);
    EXPECT_GE(strict.stats.samples, 4u * 96 * 72);
    EXPECT_TRUE(strict.image == lax.image);
}

}  // namespace
}  // namespace tessera
