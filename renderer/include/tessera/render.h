// The one-call API: render a region of a World's image on a pool of threads, tile by tile.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "tessera/image.h"
#include "tessera/region.h"
#include "tessera/render_stats.h"
#include "tessera/tiles.h"
#include "tessera/world.h"

namespace tessera {

// Called once per finished tile, from a worker thread, never two at once. Only the pixels of
// `tile` (in image coordinates) are final in `image` when it is called; `image` covers the
// rendered region, so the tile's pixels sit at (tile.x - region.x, tile.y - region.y).
// `rays` counts every ray of the tiles finished so far, this one included (for progress).
using TileCallback =
    std::function<void(const Region& tile, const Image& image, std::uint64_t rays)>;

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

// Renders `options.region` of the world's image (which must lie inside it). The pixels are
// bit-identical to the same pixels of a one-piece render whatever the region, tile size or
// thread count: every random choice is seeded from the pixel and sample, never the tile.
RenderResult render(const World& world, const RenderOptions& options = {});

}  // namespace tessera
