// The one-call API: render a region of a World's image on a pool of threads, tile by tile.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "tessera/image.h"
#include "tessera/region.h"
#include "tessera/world.h"

namespace tessera {

struct RenderStats {
    double ms = 0;                  // wall time of tracing, threads included
    std::uint64_t samples = 0;      // camera samples taken (adaptive ones included)
    std::uint64_t camera_rays = 0;  // equal to samples
    std::uint64_t camera_hits = 0;  // camera rays that hit a surface
    std::uint64_t shadow_rays = 0;
    std::uint64_t reflection_rays = 0;  // total internal reflection included
    std::uint64_t refraction_rays = 0;
    std::uint64_t triangles_dropped = 0;  // degenerate triangles of the scene, not traced
    int threads = 0;                      // threads that traced (never more than tiles)

    std::uint64_t rays() const {
        return camera_rays + shadow_rays + reflection_rays + refraction_rays;
    }
    RenderStats& operator+=(const RenderStats& o);
};

// Called once per finished tile, from a worker thread, never two at once. Only the pixels of
// `tile` (in image coordinates) are final in `image` when it is called; `image` covers the
// rendered region, so the tile's pixels sit at (tile.x - region.x, tile.y - region.y).
using TileCallback = std::function<void(const Region& tile, const Image& image)>;

struct RenderOptions {
    std::optional<Region> region;  // default: the whole image
    int threads = 0;               // 0: one per hardware thread
    int tile_size = 32;            // side of the square tiles, in pixels
    // Read every few thousand rays, inside a pixel too: render() returns soon after it is set.
    const std::atomic<bool>* cancel = nullptr;
    TileCallback on_tile;
};

struct RenderResult {
    Image image;  // region-sized, linear RGB
    RenderStats stats;
    bool cancelled = false;  // the cancel flag stopped it; unfinished tiles are black
};

// The tiles a render of `region` is cut into: squares of side `tile_size` (clipped at the
// region's right and bottom edges), in rows from the top-left. A tile callback sees them.
std::vector<Region> plan_tiles(const Region& region, int tile_size);

// Renders `options.region` of the world's image (which must lie inside it). The pixels are
// bit-identical to the same pixels of a one-piece render whatever the region, tile size or
// thread count: every random choice is seeded from the pixel and sample, never the tile.
RenderResult render(const World& world, const RenderOptions& options = {});

}  // namespace tessera
