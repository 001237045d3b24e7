#include "tessera/render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "hash.h"
#include "sampler.h"
#include "shading.h"
#include "tiles.h"
#include "world_data.h"

namespace tessera {
namespace {

using detail::hash;

// Label of the camera sample patterns among a pixel's keys.
constexpr std::uint64_t kCameraPattern = 0xca3e7aull;

double luminance(const Color& c) {
    return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
}

// The estimate of one pixel: the mean of its camera samples. With `adaptive`, samples come in
// batches of `samples` until the standard error of the mean luminance is at most the
// threshold, or max_samples are taken. Everything here depends on the pixel alone.
Color estimate_pixel(const detail::WorldData& w, detail::Tracer& tracer, int x, int y) {
    const RenderSettings& s = w.settings;
    const std::uint64_t pixel =
        hash(s.seed, static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y));
    if (s.samples == 1 && !s.adaptive) {
        return tracer.trace_camera(w.camera.ray(x + 0.5, y + 0.5), hash(pixel, 0));
    }
    const int limit = s.adaptive ? s.adaptive->max_samples : s.samples;
    Color sum;
    int n = 0;
    double mean = 0, m2 = 0;  // Welford's running variance of the luminance
    for (std::uint64_t batch = 0; n < limit; ++batch) {
        const auto count = static_cast<std::uint32_t>(std::min(s.samples, limit - n));
        const std::uint64_t pattern = hash(pixel, kCameraPattern, batch);
        for (std::uint32_t k = 0; k < count; ++k) {
            detail::Point2 p{0.5, 0.5};
            if (s.samples > 1 || batch > 0) p = detail::sample_2d(s.sampler, pattern, k, count);
            const Color c = tracer.trace_camera(w.camera.ray(x + p.x, y + p.y), hash(pixel, n));
            sum += c;
            ++n;
            const double l = luminance(c), delta = l - mean;
            mean += delta / n;
            m2 += delta * (l - mean);
        }
        if (!s.adaptive) break;
        if (n >= 2 && std::sqrt(m2 / (n - 1) / n) <= s.adaptive->threshold) break;
    }
    return sum / n;
}

void check_region(const Region& r, const ImageSpec& image) {
    if (r.width <= 0 || r.height <= 0 || r.x < 0 || r.y < 0 || r.x > image.width - r.width ||
        r.y > image.height - r.height) {
        throw std::invalid_argument("region " + std::to_string(r.x) + "," + std::to_string(r.y) +
                                    "," + std::to_string(r.width) + "," + std::to_string(r.height) +
                                    " is not inside the " + std::to_string(image.width) + "x" +
                                    std::to_string(image.height) + " image");
    }
}

}  // namespace

RenderStats& RenderStats::operator+=(const RenderStats& o) {
    samples += o.samples;
    camera_rays += o.camera_rays;
    camera_hits += o.camera_hits;
    shadow_rays += o.shadow_rays;
    reflection_rays += o.reflection_rays;
    refraction_rays += o.refraction_rays;
    return *this;
}

RenderResult render(const World& world, const RenderOptions& options) {
    const detail::WorldData& w = world.data();
    const Region region = options.region.value_or(Region{0, 0, w.image.width, w.image.height});
    check_region(region, w.image);
    const std::vector<Region> tiles = detail::plan_tiles(region, std::max(1, options.tile_size));
    int threads = options.threads > 0
                      ? options.threads
                      : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    threads = static_cast<int>(std::min<std::size_t>(threads, tiles.size()));

    RenderResult result;
    result.image = Image(region.width, region.height);
    std::vector<RenderStats> worker_stats(threads);
    std::mutex report;
    std::atomic<bool> cancelled{false};
    const auto start = std::chrono::steady_clock::now();

    detail::run_tiles(tiles.size(), threads, [&](std::size_t index, int worker) {
        const Region& tile = tiles[index];
        detail::Tracer tracer(w, worker_stats[worker]);
        for (int y = tile.y; y < tile.y + tile.height; ++y) {
            if (options.cancel && options.cancel->load(std::memory_order_relaxed)) {
                cancelled = true;
                return false;
            }
            for (int x = tile.x; x < tile.x + tile.width; ++x) {
                result.image.set(x - region.x, y - region.y, estimate_pixel(w, tracer, x, y));
            }
        }
        if (options.on_tile) {
            const std::lock_guard lock(report);
            options.on_tile(tile, result.image);
        }
        return true;
    });

    for (const RenderStats& s : worker_stats)
        result.stats += s;
    result.stats.samples = result.stats.camera_rays;
    result.stats.triangles_dropped = w.info.triangles_dropped;
    result.stats.threads = threads;
    result.stats.ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    result.cancelled = cancelled;
    return result;
}

}  // namespace tessera
