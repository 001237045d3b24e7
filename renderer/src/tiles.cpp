#include "tiles.h"

#include "tessera/render.h"

#include <algorithm>
#include <atomic>
#include <boost/asio/post.hpp>
#include <boost/asio/thread_pool.hpp>

namespace tessera {

std::vector<Region> plan_tiles(const Region& region, int tile_size) {
    std::vector<Region> tiles;
    for (int y = region.y; y < region.y + region.height; y += tile_size) {
        for (int x = region.x; x < region.x + region.width; x += tile_size) {
            tiles.push_back({x, y, std::min(tile_size, region.x + region.width - x),
                             std::min(tile_size, region.y + region.height - y)});
        }
    }
    return tiles;
}

}  // namespace tessera

namespace tessera::detail {

void run_tiles(std::size_t count, int threads,
               const std::function<bool(std::size_t tile, int worker)>& work) {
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
