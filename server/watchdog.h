// Deadlines on one thread of their own: "call this in 600 s unless disarmed first". The render
// time limit is one: a render that is still tracing when its deadline fires gets its cancel
// flag set, which the tracer checks before every tile row.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>

namespace tessera::server {

class Watchdog {
  public:
    Watchdog();
    ~Watchdog();  // deadlines not yet fired never fire
    Watchdog(const Watchdog&) = delete;
    Watchdog& operator=(const Watchdog&) = delete;

    using Ticket = std::uint64_t;

    // Calls `fire` on the watchdog's thread once `after` has passed, unless disarmed first.
    Ticket arm(std::chrono::steady_clock::duration after, std::function<void()> fire);
    // Takes the deadline back (no effect once it has fired).
    void disarm(Ticket ticket);

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace tessera::server
