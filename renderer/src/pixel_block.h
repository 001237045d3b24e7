// Estimating the pixels of a block of at most 4 x 4: their camera rays go through the BVH
// together as a packet, sample by sample, and each pixel's estimate is exactly what it would
// be alone (the same rays, the same hits, summed in the same order).
#pragma once

#include <cstdint>

#include "shading.h"
#include "world_data.h"

namespace tessera::detail {

inline constexpr int kBlockSide = 4;

// The estimates of the pixels (x0 + i, y0 + j), i < width, j < height (at most kBlockSide
// each), row by row into `out`: the mean of each pixel's camera samples. With adaptive
// sampling, a pixel takes further batches of `samples` (one ray at a time) until the standard
// error of its mean luminance is at most the threshold, or max_samples are taken.
void estimate_block(const WorldData& world, Tracer& tracer, int x0, int y0, int width, int height,
                    Color* out);

}  // namespace tessera::detail
