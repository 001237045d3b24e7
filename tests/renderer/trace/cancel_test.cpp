// The cancel flag stops a render soon after it is set, whatever one pixel costs: inside a
// pixel's ray tree of 2^31 rays, and inside a pixel of millions of camera samples.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <memory>
#include <thread>

#include "scene_files.h"
#include "tessera/render.h"
#include "tessera/world.h"

namespace tessera {
namespace {

using namespace std::chrono_literals;

// A render that a cancelled flag must stop: it is set after 50 ms, and render() must return
// within 1 s of that (it takes minutes uncancelled). A render that does not return ends the
// process, failed, rather than hanging the test: the worker is left running, detached, on
// objects it owns.
RenderResult render_then_cancel(const Scene& scene, int threads) {
    struct Job {
        World world;
        std::atomic<bool> cancel{false};
        std::promise<RenderResult> done;
    };
    auto job = std::shared_ptr<Job>(new Job{World(scene)});
    std::future<RenderResult> result = job->done.get_future();
    std::thread([job, threads] {
        RenderOptions o;
        o.threads = threads;
        o.cancel = &job->cancel;
        job->done.set_value(render(job->world, o));
    }).detach();
    std::this_thread::sleep_for(50ms);
    EXPECT_EQ(result.wait_for(0s), std::future_status::timeout) << "the render was too quick";
    job->cancel = true;
    if (result.wait_for(1s) != std::future_status::ready) {
        std::fprintf(stderr, "FAILED: render() did not return within 1 s of the cancel flag\n");
        std::fflush(stderr);
        std::_Exit(EXIT_FAILURE);
    }
    return result.get();
}

TEST(Cancel, StopsInsideOnePixelsRayTree) {
    // 1 x 1 pixel, 38 planes that reflect and transmit everything, depth 30, no cut-off.
    const Scene scene =
        testing::read_scene(std::string(TESSERA_RENDERER_DATA_DIR) + "/exponential-ray-tree.json");
    for (int threads : {1, 2}) {
        const RenderResult r = render_then_cancel(scene, threads);
        EXPECT_TRUE(r.cancelled) << threads << " threads";
    }
}

TEST(Cancel, StopsInsideOnePixelsCameraSamples) {
    // 1 x 1 pixel of 2^28 camera samples, each a camera ray and a shadow ray.
    Scene scene;
    scene.image = {1, 1};
    scene.render.samples = 1 << 28;
    scene.lights = {PointLight{{0, 5, -5}}};
    scene.objects = {Plane{{0, 0, 1}, {0, 0, -1}, {}}};
    const RenderResult r = render_then_cancel(scene, 1);
    EXPECT_TRUE(r.cancelled);
}

TEST(Cancel, UncancelledRenderIsComplete) {
    // The flag there but never set: the countdown reads it and the render goes on.
    const World world(testing::example_scene("whitted"));
    std::atomic<bool> cancel{false};
    RenderOptions o;
    o.region = Region{300, 200, 40, 30};
    o.threads = 2;
    const RenderResult plain = render(world, o);
    o.cancel = &cancel;
    const RenderResult flagged = render(world, o);
    EXPECT_FALSE(flagged.cancelled);
    EXPECT_TRUE(flagged.image == plain.image);
    EXPECT_EQ(flagged.stats.rays(), plain.stats.rays());
}

}  // namespace
}  // namespace tessera
