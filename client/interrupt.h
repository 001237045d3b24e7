// SIGINT and SIGTERM during a render: cancel it, clean up, then die of the signal.
#pragma once

#include <atomic>
#include <csignal>

namespace tessera::client {

// While an InterruptGuard lives, SIGINT and SIGTERM only set a flag: a render in progress is
// cancelled (the library checks the flag between tile rows), the caller removes what it was
// writing and calls die_of_signal(), so that the parent sees the program killed by the signal,
// as it would without the handler. A second signal kills at once (SA_RESETHAND).
class InterruptGuard {
  public:
    InterruptGuard();
    ~InterruptGuard();
    InterruptGuard(const InterruptGuard&) = delete;
    InterruptGuard& operator=(const InterruptGuard&) = delete;

    // The flag to hand to RenderOptions::cancel.
    static const std::atomic<bool>* cancel_flag();
    // The signal that arrived, or 0.
    static int signal();

  private:
    static constexpr int kSignals[2] = {SIGINT, SIGTERM};
    struct sigaction old_[2]{};
};

[[noreturn]] void die_of_signal(int signal_number);

}  // namespace tessera::client
