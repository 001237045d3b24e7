// How many bytes of request bodies are parsed at once. Reading a scene costs up to about 22
// bytes of memory per byte of its text (a 63 MiB body of small arrays peaks at 1.4 GB: the
// JSON tree, then the scene), and every HTTP worker may parse at once, so bounding each body
// (--max-body-mb) does not bound the sum. A body takes its size from this budget before it is
// parsed and gives it back after: with a budget of one largest body, the memory for parsing
// is that of one largest body at a time, however many arrive together. A body that cannot get
// its share in time is refused 503 busy (the client may retry).
#pragma once

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace tessera::server {

class ParseBudget {
  public:
    explicit ParseBudget(std::uint64_t bytes) : free_(bytes), capacity_(bytes) {}

    // Bytes taken from the budget, given back when it goes out of scope.
    class Share {
      public:
        Share() = default;
        Share(Share&& other) noexcept : budget_(other.budget_), bytes_(other.bytes_) {
            other.budget_ = nullptr;
        }
        Share& operator=(Share&&) = delete;
        ~Share() {
            if (budget_) budget_->give_back(bytes_);
        }
        explicit operator bool() const { return budget_ != nullptr; }

      private:
        friend class ParseBudget;
        Share(ParseBudget* budget, std::uint64_t bytes) : budget_(budget), bytes_(bytes) {}
        ParseBudget* budget_ = nullptr;
        std::uint64_t bytes_ = 0;
    };

    // Takes `bytes` (at most the whole budget), waiting up to `wait` for them; an empty Share
    // when they did not come free in time.
    Share take(std::uint64_t bytes, std::chrono::milliseconds wait) {
        bytes = std::min(bytes, capacity_);
        std::unique_lock lock(mutex_);
        if (!freed_.wait_for(lock, wait, [&] { return free_ >= bytes; })) return {};
        free_ -= bytes;
        return Share(this, bytes);
    }

    std::uint64_t free_bytes() const {
        std::lock_guard lock(mutex_);
        return free_;
    }

  private:
    void give_back(std::uint64_t bytes) {
        {
            std::lock_guard lock(mutex_);
            free_ += bytes;
        }
        freed_.notify_all();
    }

    mutable std::mutex mutex_;
    std::condition_variable freed_;
    std::uint64_t free_;
    const std::uint64_t capacity_;
};

}  // namespace tessera::server
