// A one-line progress bar on stderr (tiles done, rays per second, time left), drawn only when
// stderr is a terminal (and not turned off: --quiet) and at most ten times a second.
#pragma once

#include <chrono>
#include <cstdint>

namespace tessera::client {

class ProgressBar {
  public:
    explicit ProgressBar(bool wanted = true);  // enabled when wanted and stderr is a terminal
    ~ProgressBar();                            // finish()

    // Ends the line if anything was drawn, so that what follows on stderr has its own; draws
    // nothing more.
    void finish();

    bool enabled() const { return enabled_; }
    // `rays` traced in `seconds` by the `done` tiles of `total`.
    void update(int done, int total, std::uint64_t rays, double seconds);

  private:
    bool enabled_ = false;
    bool drawn_ = false;
    std::chrono::steady_clock::time_point last_{};
};

}  // namespace tessera::client
