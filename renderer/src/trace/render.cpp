#include "tessera/render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "trace/pixel_block.h"
#include "trace/shading.h"
#include "trace/tile_pool.h"
#include "world/world_data.h"

namespace tessera {
namespace {

void check_region(const Region& r, const ImageSpec& image) {
    if (!r.fits_inside(image.width, image.height)) {
        throw std::invalid_argument("region " + std::to_string(r.x) + "," + std::to_string(r.y) +
                                    "," + std::to_string(r.width) + "," + std::to_string(r.height) +
                                    " is not inside the " + std::to_string(image.width) + "x" +
                                    std::to_string(image.height) + " image");
    }
}

}  // namespace

RenderResult render(const World& world, const RenderOptions& options) {
    const detail::WorldData& w = world.data();
    const Region region = options.region.value_or(Region{0, 0, w.image.width, w.image.height});
    check_region(region, w.image);
    const std::vector<Region> tiles = plan_tiles(region, std::max(1, options.tile_size));
    int threads = options.threads > 0
                      ? options.threads
                      : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    threads = static_cast<int>(std::min<std::size_t>(threads, tiles.size()));

    RenderResult result;
    result.image = Image(region.width, region.height);
    // Each worker counts its rays in a cache line of its own: counters of two threads on one
    // line would pass it between their cores at every ray.
    struct alignas(64) WorkerStats {
        RenderStats stats;
    };
    std::vector<WorkerStats> worker_stats(threads);
    std::mutex report;
    std::uint64_t rays_reported = 0;  // of the tiles reported so far, under `report`
    std::atomic<bool> cancelled{false};
    const auto start = std::chrono::steady_clock::now();

    detail::run_tiles(tiles.size(), threads, [&](std::size_t index, int worker) {
        const Region& tile = tiles[index];
        detail::Tracer tracer(w, worker_stats[worker].stats, options.cancel);
        const std::uint64_t rays_before = tracer.rays();
        // Blocks of 4 x 4 pixels, whose camera rays are traced as packets; the cancel flag is
        // checked before each row of blocks and every Tracer::kCancelInterval rays.
        std::vector<Color> pixels(static_cast<std::size_t>(tile.width) * tile.height);
        if (!detail::estimate_area(w, tracer, tile, options.cancel, pixels.data())) {
            cancelled = true;
            return false;
        }
        for (int j = 0; j < tile.height; ++j) {
            for (int i = 0; i < tile.width; ++i) {
                result.image.set(tile.x + i - region.x, tile.y + j - region.y,
                                 pixels[static_cast<std::size_t>(j) * tile.width + i]);
            }
        }
        if (options.on_tile) {
            const std::lock_guard lock(report);
            rays_reported += tracer.rays() - rays_before;
            options.on_tile(tile, result.image, rays_reported);
        }
        return true;
    });

    for (const WorkerStats& s : worker_stats)
        result.stats += s.stats;
    result.stats.samples = result.stats.camera_rays;
    result.stats.triangles_dropped = w.info.triangles_dropped;
    result.stats.normals_replaced = w.info.normals_replaced;
    result.stats.threads = threads;
    result.stats.ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    result.cancelled = cancelled;
    return result;
}

}  // namespace tessera
