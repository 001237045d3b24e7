// World(scene, threads): the BVH build runs on at most `threads` threads, and builds the same
// world whatever the count.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <thread>

#include "tessera/render.h"
#include "tessera/world.h"

namespace tessera {
namespace {

// A bumpy grid of 2 x 399 x 399 triangles: enough items for the build to split its top levels
// among threads (bvh.cpp, kParallelItems) for a good part of a second.
Scene large_mesh() {
    constexpr int kSide = 400;
    Mesh m;
    for (int y = 0; y < kSide; ++y) {
        for (int x = 0; x < kSide; ++x) {
            const double bump = 0.05 * std::sin(x * 0.7) * std::cos(y * 0.3);
            m.positions.push_back({4.0 * x / kSide - 2, 4.0 * y / kSide - 2, bump});
        }
    }
    for (std::uint32_t y = 0; y + 1 < kSide; ++y) {
        for (std::uint32_t x = 0; x + 1 < kSide; ++x) {
            const std::uint32_t i = y * kSide + x;
            m.triangles.push_back({i, i + 1, i + kSide});
            m.triangles.push_back({i + 1, i + kSide + 1, i + kSide});
        }
    }
    Scene s;
    s.image = {32, 24};
    s.lights = {PointLight{{1, 2, -4}}};
    s.objects.push_back(std::move(m));
    return s;
}

// Threads of this process now (Linux: one entry per thread in /proc/self/task).
int live_threads() {
    int n = 0;
    for ([[maybe_unused]] const auto& task :
         std::filesystem::directory_iterator("/proc/self/task")) {
        ++n;
    }
    return n;
}

// The most threads this process ran while building the world on `threads`, a watcher thread
// (counted) looking every 50 microseconds.
int most_threads_while_building(const Scene& scene, int threads) {
    std::atomic<bool> done{false};
    std::atomic<int> most{0};
    std::thread watcher([&] {
        while (!done.load()) {
            most = std::max(most.load(), live_threads());
            std::this_thread::sleep_for(std::chrono::microseconds(50));
        }
    });
    const World world(scene, threads);
    done = true;
    watcher.join();
    return most;
}

TEST(WorldThreads, BuildRunsOnAtMostTheThreadsAsked) {
    const Scene scene = large_mesh();
    // A thread started and joined first: a runtime that adds a thread of its own at the first
    // thread start (ThreadSanitizer's background thread) has done so before `before` is taken.
    std::thread([] {}).join();
    const int before = live_threads();
    for (int threads : {1, 2, 3}) {
        // The build's threads, the calling one included, and the watcher.
        EXPECT_LE(most_threads_while_building(scene, threads), before + threads) << threads;
    }
    // The watcher sees the threads that a build asked for more starts (it would see the ones
    // above, were there any).
    EXPECT_GE(most_threads_while_building(scene, 4), before + 2);
}

TEST(WorldThreads, SameWorldWhateverTheCount) {
    const Scene scene = large_mesh();
    const World one(scene, 1);
    const RenderResult reference = render(one, {});
    for (int threads : {0, 3}) {
        const World many(scene, threads);
        EXPECT_EQ(many.info().bvh_nodes, one.info().bvh_nodes) << threads;
        EXPECT_EQ(many.info().bvh_bytes, one.info().bvh_bytes) << threads;
        const RenderResult r = render(many, {});
        EXPECT_TRUE(r.image == reference.image) << threads;
        EXPECT_EQ(r.stats.rays(), reference.stats.rays()) << threads;
    }
}

}  // namespace
}  // namespace tessera
