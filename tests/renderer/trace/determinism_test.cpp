// A region's pixels are bit-identical to the same pixels of a one-piece render, for every
// tile size, thread count and region: the renderer's promise to distributed tile jobs.
#include <gtest/gtest.h>

#include "scene_files.h"
#include "tessera/render.h"
#include "tessera/world.h"

namespace tessera {
namespace {

// Soft shadows (an area light of 16 samples) with 4 camera samples, small enough to be quick.
Scene noisy_scene(SamplerKind sampler) {
    Scene s = testing::example_scene("soft-shadows");
    s.image = {48, 36};
    s.render.samples = 4;
    s.render.sampler = sampler;
    for (Light& l : s.lights)
        std::get<RectLight>(l).samples = 16;
    return s;
}

RenderResult render_with(const World& world, int tile, int threads,
                         std::optional<Region> region = std::nullopt) {
    RenderOptions o;
    o.tile_size = tile;
    o.threads = threads;
    o.region = region;
    return render(world, o);
}

class Determinism : public ::testing::TestWithParam<SamplerKind> {};

TEST_P(Determinism, AnyTilingAndThreadCountGivesTheSameBits) {
    const World world(noisy_scene(GetParam()));
    const RenderResult reference = render_with(world, 64, 1);
    for (int tile : {1, 7, 16, 64}) {
        for (int threads : {1, 2}) {
            const RenderResult r = render_with(world, tile, threads);
            EXPECT_TRUE(r.image == reference.image) << "tile " << tile << ", threads " << threads;
            EXPECT_EQ(r.stats.rays(), reference.stats.rays());
        }
    }
}

TEST_P(Determinism, RegionsMatchTheWholeImage) {
    const World world(noisy_scene(GetParam()));
    const RenderResult whole = render_with(world, 16, 2);
    for (const Region& region : {Region{0, 0, 48, 36}, Region{5, 3, 17, 11}, Region{47, 35, 1, 1},
                                 Region{0, 20, 48, 16}}) {
        for (int tile : {1, 7, 64}) {
            const RenderResult part = render_with(world, tile, 2, region);
            EXPECT_TRUE(part.image == whole.image.crop(region))
                << "region " << region.x << "," << region.y << "," << region.width << ","
                << region.height << " tile " << tile;
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Samplers, Determinism,
                         ::testing::Values(SamplerKind::random, SamplerKind::stratified,
                                           SamplerKind::sobol),
                         [](const auto& test_info) {
                             switch (test_info.param) {
                                 case SamplerKind::random:
                                     return std::string("random");
                                 case SamplerKind::stratified:
                                     return std::string("stratified");
                                 default:
                                     return std::string("sobol");
                             }
                         });

TEST(Determinism, AdaptiveSamplingIsPerPixelToo) {
    Scene s = noisy_scene(SamplerKind::sobol);
    s.render.adaptive = AdaptiveSpec{0.002, 32};
    const World world(s);
    const RenderResult whole = render_with(world, 64, 1);
    const Region region{10, 10, 13, 9};
    EXPECT_TRUE(render_with(world, 7, 2, region).image == whole.image.crop(region));
    EXPECT_TRUE(render_with(world, 5, 2).image == whole.image);
    // Adaptive spends different counts on different pixels: more than the base, fewer than
    // the maximum everywhere.
    EXPECT_GT(whole.stats.samples, 4u * 48 * 36);
    EXPECT_LT(whole.stats.samples, 32u * 48 * 36);
}

TEST(Determinism, AdaptiveWithOtherSamplersAndAdaptiveLightsIsPerPixelToo) {
    for (SamplerKind sampler : {SamplerKind::random, SamplerKind::stratified}) {
        Scene s = noisy_scene(sampler);
        s.render.adaptive = AdaptiveSpec{0.002, 32};
        std::get<RectLight>(s.lights[0]).adaptive = 1;
        const World world(s);
        const RenderResult whole = render_with(world, 64, 1);
        const Region region{3, 17, 21, 11};
        EXPECT_TRUE(render_with(world, 6, 2, region).image == whole.image.crop(region));
        EXPECT_TRUE(render_with(world, 9, 2).image == whole.image);
    }
}

TEST(Determinism, SobolAdaptivePixelAtItsLimitEqualsTheFixedCount) {
    // Sobol' samples come from one sequence per pixel, so a pixel that adaptive sampling takes
    // to max_samples has exactly the samples, and the value, of a fixed count of that many.
    // With a threshold no noisy pixel meets, only pixels with no spread at all, in their own
    // samples or against their neighbours (the open sky here), stop at the first batch, and
    // theirs is the value every further sample would have added too.
    Scene adaptive = noisy_scene(SamplerKind::sobol);
    adaptive.render.adaptive = AdaptiveSpec{1e-12, 16};
    Scene fixed = noisy_scene(SamplerKind::sobol);
    fixed.render.samples = 16;
    const RenderResult a = render_with(World(adaptive), 16, 2);
    const RenderResult f = render_with(World(fixed), 16, 2);
    EXPECT_GT(a.stats.samples, 12u * 48 * 36);  // most pixels went to the limit
    EXPECT_TRUE(a.image == f.image);
}

TEST(Determinism, SameSceneSameSeedSameBitsOtherSeedOtherBits) {
    Scene s = noisy_scene(SamplerKind::stratified);
    const RenderResult a = render_with(World(s), 16, 2);
    const RenderResult b = render_with(World(s), 16, 2);
    EXPECT_TRUE(a.image == b.image);
    s.render.seed = 1;
    EXPECT_FALSE(render_with(World(s), 16, 2).image == a.image);
}

TEST(Determinism, CancelStopsBeforeTheNextTile) {
    const World world(noisy_scene(SamplerKind::random));
    std::atomic<bool> cancel{false};
    int tiles = 0;
    RenderOptions o;
    o.tile_size = 4;
    o.threads = 1;
    o.cancel = &cancel;
    o.on_tile = [&](const Region&, const Image&, std::uint64_t) {
        if (++tiles == 3) cancel = true;
    };
    const RenderResult r = render(world, o);
    EXPECT_TRUE(r.cancelled);
    EXPECT_EQ(tiles, 3);
}

TEST(Determinism, ProgressReportsEveryTileWithItsPixels) {
    const World world(noisy_scene(SamplerKind::stratified));
    const RenderResult whole = render_with(world, 64, 1);
    RenderOptions o;
    o.tile_size = 10;
    o.threads = 2;
    int tiles = 0, pixels = 0;
    std::uint64_t rays = 0;
    o.on_tile = [&](const Region& t, const Image& image, std::uint64_t rays_so_far) {
        ++tiles;
        EXPECT_GT(rays_so_far, rays);  // every tile traces rays, and the count only grows
        rays = rays_so_far;
        pixels += t.width * t.height;
        for (int y = t.y; y < t.y + t.height; ++y)
            for (int x = t.x; x < t.x + t.width; ++x)
                ASSERT_EQ(image.at(x, y), whole.image.at(x, y));
    };
    const RenderResult r = render(world, o);
    EXPECT_EQ(tiles, 5 * 4);
    EXPECT_EQ(pixels, 48 * 36);
    EXPECT_EQ(rays, r.stats.rays());  // the last tile's count is the render's
}

}  // namespace
}  // namespace tessera
