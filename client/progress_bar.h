// A one-line progress bar on stderr (tiles done, rays per second, time left), drawn only when
// stderr is a terminal and at most ten times a second.
#pragma once

#include <chrono>
#include <cstdint>

namespace tessera::client {

class ProgressBar {
  public:
    ProgressBar();  // enabled when stderr is a terminal
    ~ProgressBar();  // ends the line if anything was drawn

    void update(int done, int total, std::uint64_t rays, double seconds);

  private:
    bool enabled_ = false;
    bool drawn_ = false;
    std::chrono::steady_clock::time_point last_{};
};

}  // namespace tessera::client
