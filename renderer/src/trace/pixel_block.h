// Estimating pixels: camera rays of blocks of at most 4 x 4 pixels go through the BVH together
// as a packet, sample by sample, and each pixel's estimate is exactly what it would be alone
// (the same rays, the same hits, summed in the same order).
#pragma once

#include <atomic>
#include <cstdint>

#include "tessera/region.h"
#include "trace/shading.h"
#include "world/world_data.h"

namespace tessera::detail {

inline constexpr int kBlockSide = 4;

// The estimates of the pixels of `area` (inside the image), row by row into `out`
// (area.width * area.height colours): the mean of each pixel's camera samples.
//
// With adaptive sampling a pixel takes further batches of `samples` while the next batch is
// expected to remove enough squared error per ray (docs/architecture.md, "Adaptive sampling").
//
// Returns false, with `out` incomplete, when `cancel` was set: it is checked before each row
// of blocks, and `tracer` (made with the same flag) reads it every few thousand rays.
bool estimate_area(const WorldData& world, Tracer& tracer, const Region& area,
                   const std::atomic<bool>* cancel, Color* out);

}  // namespace tessera::detail
