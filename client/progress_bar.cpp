#include "progress_bar.h"

#include <unistd.h>

#include <cstdio>
#include <string>

namespace tessera::client {

ProgressBar::ProgressBar(bool wanted) : enabled_(wanted && ::isatty(STDERR_FILENO) == 1) {}

ProgressBar::~ProgressBar() {
    finish();
}

void ProgressBar::finish() {
    if (drawn_) std::fputc('\n', stderr);
    drawn_ = false;
    enabled_ = false;
}

void ProgressBar::update(int done, int total, std::uint64_t rays, double seconds) {
    if (!enabled_ || total <= 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total && drawn_ && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(static_cast<long long>(kWidth) * done / total);
    std::string bar(static_cast<std::size_t>(filled), '=');
    bar.resize(kWidth, ' ');
    const double rate = seconds > 0 ? static_cast<double>(rays) / seconds : 0;
    const double left = done > 0 ? seconds * (total - done) / done : 0;
    std::fprintf(stderr, "\r[%s] %d/%d tiles, %.1f Mrays/s, %.0f s left  ", bar.c_str(), done,
                 total, rate / 1e6, left);
    std::fflush(stderr);
    drawn_ = true;
}

}  // namespace tessera::client
