// How many bytes of request bodies are parsed at once. Reading a scene costs up to about 22
// bytes of memory per byte of its text (a 63 MiB body of small arrays peaks at 1.4 GB: the
// JSON tree, then the scene), and every HTTP worker may parse at once, so bounding each body
// (--max-body-mb) does not bound the sum. A body takes its size from this budget before it is
// parsed and gives it back after: with a budget of one largest body, the memory for parsing
// is that of one largest body at a time, however many arrive together. A body that cannot get
// its share in time is refused 503 busy (the client may retry).
// The same budget covers reading: a body's share grows as its bytes (inflated ones, for a
// gzip body) arrive, before they are stored, so the bodies being read, inflated and parsed
// hold at most the budget together, not one --max-body-mb per HTTP worker.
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
        std::uint64_t bytes() const { return bytes_; }

        // Grows the share to `total` bytes (at most the whole budget), waiting until
        // `deadline` for them; false, the share unchanged, when they did not come free.
        bool grow_to(std::uint64_t total, std::chrono::steady_clock::time_point deadline) {
            if (!budget_) return false;
            total = std::min(total, budget_->capacity_);
            if (total <= bytes_) return true;
            if (!budget_->take_until(total - bytes_, deadline)) return false;
            bytes_ = total;
            return true;
        }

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
        if (!take_until(bytes, std::chrono::steady_clock::now() + wait)) return {};
        return Share(this, bytes);
    }

    // A share of nothing yet, to grow as a body arrives.
    Share empty_share() { return Share(this, 0); }

    std::uint64_t free_bytes() const {
        std::lock_guard lock(mutex_);
        return free_;
    }

  private:
    bool take_until(std::uint64_t bytes, std::chrono::steady_clock::time_point deadline) {
        std::unique_lock lock(mutex_);
        if (!freed_.wait_until(lock, deadline, [&] { return free_ >= bytes; })) return false;
        free_ -= bytes;
        return true;
    }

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
