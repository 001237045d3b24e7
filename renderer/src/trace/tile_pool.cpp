#include "trace/tile_pool.h"

#include <atomic>
#include <boost/asio/post.hpp>
#include <boost/asio/thread_pool.hpp>

namespace tessera::detail {

void run_tiles(std::size_t count, int threads,
               const std::function<bool(std::size_t tile, int worker)>& work) {
    // One worker works on the calling thread: a pool of one would start and join a thread
    // for every render, and a server of one thread renders each tile of a farm's render so.
    if (threads <= 1) {
        for (std::size_t tile = 0; tile < count; ++tile) {
            if (!work(tile, 0)) return;
        }
        return;
    }
    std::atomic<std::size_t> next{0};
    std::atomic<bool> stop{false};
    boost::asio::thread_pool pool(static_cast<std::size_t>(threads));
    for (int worker = 0; worker < threads; ++worker) {
        boost::asio::post(pool, [&, worker] {
            while (!stop.load(std::memory_order_relaxed)) {
                const std::size_t tile = next.fetch_add(1, std::memory_order_relaxed);
                if (tile >= count) return;
                if (!work(tile, worker)) stop.store(true, std::memory_order_relaxed);
            }
        });
    }
    pool.join();
}

}  // namespace tessera::detail
