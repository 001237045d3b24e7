// The render pool's admission: slots, queue places, refusal beyond them, the drain, and a
// queued task taken back.
#include "render_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace tessera::server {
namespace {

// A task that holds its slot until released.
struct Gate {
    std::mutex mutex;
    std::condition_variable cv;
    bool open = false;
    std::atomic<int> started{0};

    RenderPool::Task task() {
        return [this](const RenderPool::FreeSlot&) {
            ++started;
            std::unique_lock lock(mutex);
            cv.wait(lock, [this] { return open; });
        };
    }
    void release() {
        {
            const std::lock_guard lock(mutex);
            open = true;
        }
        cv.notify_all();
    }
};

bool eventually(const std::function<bool()>& condition) {
    for (int i = 0; i < 4000 * TESSERA_TEST_SLOWDOWN && !condition(); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return condition();
}

using Admission = RenderPool::Admission;

TEST(RenderPool, AdmitsSlotsPlusQueueThenRefuses) {
    Gate gate;
    RenderPool pool(2, 1);
    EXPECT_EQ(pool.submit(gate.task()).admission, Admission::accepted);
    EXPECT_EQ(pool.submit(gate.task()).admission, Admission::accepted);
    EXPECT_EQ(pool.submit(gate.task()).admission, Admission::accepted);
    EXPECT_TRUE(eventually([&] { return pool.running() == 2; }));
    EXPECT_EQ(pool.queued(), 1);
    EXPECT_EQ(pool.admission(), Admission::full);
    EXPECT_EQ(pool.submit(gate.task()).admission, Admission::full);
    gate.release();
    EXPECT_TRUE(pool.wait_idle(std::chrono::steady_clock::now() + std::chrono::seconds(20)));
    EXPECT_EQ(gate.started, 3);
    EXPECT_EQ(pool.admission(), Admission::accepted);
}

TEST(RenderPool, AQueuedTaskTakenBackGivesItsPlaceAndNeverRuns) {
    Gate gate;
    RenderPool pool(1, 1);
    pool.submit(gate.task());
    EXPECT_TRUE(eventually([&] { return pool.running() == 1; }));
    std::atomic<bool> ran{false};
    auto queued = pool.submit([&](const RenderPool::FreeSlot&) { ran = true; });
    ASSERT_EQ(queued.admission, Admission::accepted);
    EXPECT_EQ(pool.admission(), Admission::full);
    EXPECT_TRUE(queued.withdraw());
    EXPECT_FALSE(queued.withdraw());  // once
    EXPECT_EQ(pool.queued(), 0);
    EXPECT_EQ(pool.admission(), Admission::accepted);
    gate.release();
    EXPECT_TRUE(pool.wait_idle(std::chrono::steady_clock::now() + std::chrono::seconds(20)));
    EXPECT_FALSE(ran);
}

TEST(RenderPool, ASlotGivenBackEarlyIsFreeBeforeTheTaskReturns) {
    RenderPool pool(1, 0);
    std::mutex mutex;
    std::condition_variable cv;
    bool freed = false, done = false;
    pool.submit([&](const RenderPool::FreeSlot& free_slot) {
        free_slot();
        std::unique_lock lock(mutex);
        freed = true;
        cv.notify_all();
        cv.wait(lock, [&] { return done; });
    });
    {
        std::unique_lock lock(mutex);
        cv.wait(lock, [&] { return freed; });
    }
    EXPECT_EQ(pool.running(), 0);
    EXPECT_EQ(pool.admission(), Admission::accepted);
    {
        const std::lock_guard lock(mutex);
        done = true;
    }
    cv.notify_all();
}

TEST(RenderPool, DrainingRefusesButFinishesWhatItHas) {
    Gate gate;
    RenderPool pool(1, 4);
    pool.submit(gate.task());
    pool.submit(gate.task());
    pool.stop_accepting();
    EXPECT_EQ(pool.submit(gate.task()).admission, Admission::draining);
    EXPECT_FALSE(pool.wait_idle(std::chrono::steady_clock::now()));
    gate.release();
    EXPECT_TRUE(pool.wait_idle(std::chrono::steady_clock::now() + std::chrono::seconds(20)));
    EXPECT_EQ(gate.started, 2);
}

}  // namespace
}  // namespace tessera::server
