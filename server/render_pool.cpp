#include "render_pool.h"

#include <atomic>
#include <boost/asio/post.hpp>
#include <memory>

namespace tessera::server {

RenderPool::RenderPool(int concurrent, int queue)
    : concurrent_(concurrent), queue_(queue), pool_(static_cast<std::size_t>(concurrent)) {}

RenderPool::~RenderPool() {
    pool_.join();
}

RenderPool::Admission RenderPool::admission_locked() const {
    if (!accepting_) return Admission::draining;
    if (queued_ + running_ >= concurrent_ + queue_) return Admission::full;
    return Admission::accepted;
}

RenderPool::Admission RenderPool::admission() const {
    const std::lock_guard lock(mutex_);
    return admission_locked();
}

RenderPool::Submitted RenderPool::submit(Task task) {
    {
        const std::lock_guard lock(mutex_);
        const Admission a = admission_locked();
        if (a != Admission::accepted) return {a, {}};
        ++queued_;
        ++accepted_;
    }
    // queued -> started when a thread takes it, or queued -> withdrawn; never both.
    enum : int { kQueued, kStarted, kWithdrawn };
    auto state = std::make_shared<std::atomic<int>>(kQueued);
    // The pool has exactly `concurrent` threads, so at most that many tasks run; the rest
    // wait in its queue, which the count above bounds.
    boost::asio::post(pool_, [this, state, task = std::move(task)] {
        int expected = kQueued;
        if (!state->compare_exchange_strong(expected, kStarted)) return;  // withdrawn
        {
            const std::lock_guard lock(mutex_);
            --queued_;
            ++running_;
        }
        bool freed = false;
        const FreeSlot free_slot = [this, &freed] {
            if (freed) return;
            freed = true;
            {
                const std::lock_guard lock(mutex_);
                --running_;
            }
            idle_.notify_all();
        };
        try {
            task(free_slot);
        } catch (...) {
            // A task reports its own failures; nothing may take a pool thread down.
        }
        free_slot();
    });
    Withdraw withdraw = [this, state] {
        int expected = kQueued;
        if (!state->compare_exchange_strong(expected, kWithdrawn)) return false;
        {
            const std::lock_guard lock(mutex_);
            --queued_;
        }
        idle_.notify_all();
        return true;
    };
    return {Admission::accepted, std::move(withdraw)};
}

int RenderPool::queued() const {
    const std::lock_guard lock(mutex_);
    return queued_;
}

int RenderPool::running() const {
    const std::lock_guard lock(mutex_);
    return running_;
}

std::uint64_t RenderPool::accepted() const {
    const std::lock_guard lock(mutex_);
    return accepted_;
}

void RenderPool::stop_accepting() {
    const std::lock_guard lock(mutex_);
    accepting_ = false;
}

bool RenderPool::wait_idle(std::chrono::steady_clock::time_point deadline) const {
    std::unique_lock lock(mutex_);
    return idle_.wait_until(lock, deadline, [&] { return queued_ == 0 && running_ == 0; });
}

}  // namespace tessera::server
