// Working through tiles on a thread pool (the tiles themselves: plan_tiles in tessera/tiles.h).
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "tessera/region.h"

namespace tessera::detail {

// Calls work(tile, worker) for tile = 0, 1, ..., count - 1 on `threads` workers of a
// boost::asio::thread_pool; `worker` in [0, threads) lets the caller keep per-thread state.
// Workers take the next tile in order as they finish one; once `work` returns false, no
// further tile is started. Returns when every worker has stopped. One worker is the calling
// thread itself.
void run_tiles(std::size_t count, int threads,
               const std::function<bool(std::size_t tile, int worker)>& work);

}  // namespace tessera::detail
