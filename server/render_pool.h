// The threads that renders run on: at most `concurrent` renders at once, at most `queue` more
// waiting their turn, and a refusal beyond that, so that the server sheds load with a 503
// instead of piling work up. Renders never run on cpp-httplib's workers, whose pool is shared
// by every request (a status poll must not wait behind a ten-minute render).
#pragma once

#include <boost/asio/thread_pool.hpp>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>

namespace tessera::server {

class RenderPool {
  public:
    RenderPool(int concurrent, int queue);
    ~RenderPool();  // waits for every task
    RenderPool(const RenderPool&) = delete;
    RenderPool& operator=(const RenderPool&) = delete;

    enum class Admission { accepted, full, draining };

    // A task is handed a function that gives its slot back; it may call it before it returns
    // (a render, just before it reports its end, so that whoever learns of the end finds the
    // slot free), else the slot is given back when it returns.
    using FreeSlot = std::function<void()>;
    using Task = std::function<void(const FreeSlot& free_slot)>;

    // Takes back a task that has not started: its place in the queue is free at once and it
    // never runs. False once it has started.
    using Withdraw = std::function<bool()>;

    struct Submitted {
        Admission admission = Admission::accepted;
        Withdraw withdraw;  // set when accepted
    };

    // Runs `task` on a pool thread when a slot is free, if there is room to hold it till then.
    Submitted submit(Task task);
    // What submit() would answer now (a cheap early refusal before reading a body).
    Admission admission() const;

    int queued() const;   // accepted, not started
    int running() const;  // started, not finished
    // Accepted since the start, whatever became of them: one count that only grows, so a
    // reader can wait for it without adding gauges read at different moments (a task that
    // starts between the reads of queued() and running() is in both).
    std::uint64_t accepted() const;

    // From now on every submit() is refused with `draining`; accepted work still runs.
    void stop_accepting();
    // Waits until nothing is queued or running, or the deadline passes; true when idle.
    bool wait_idle(std::chrono::steady_clock::time_point deadline) const;

  private:
    Admission admission_locked() const;

    const int concurrent_;
    const int queue_;
    mutable std::mutex mutex_;
    mutable std::condition_variable idle_;
    int queued_ = 0;
    int running_ = 0;
    std::uint64_t accepted_ = 0;
    bool accepting_ = true;
    boost::asio::thread_pool pool_;  // last: its threads use the members above
};

}  // namespace tessera::server
