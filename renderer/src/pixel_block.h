// Estimating pixels: camera rays of blocks of at most 4 x 4 pixels go through the BVH together
// as a packet, sample by sample, and each pixel's estimate is exactly what it would be alone
// (the same rays, the same hits, summed in the same order).
#pragma once

#include <atomic>
#include <cstdint>

#include "shading.h"
#include "tessera/region.h"
#include "world_data.h"

namespace tessera::detail {

inline constexpr int kBlockSide = 4;

// The estimates of the pixels of `area` (inside the image), row by row into `out`
// (area.width * area.height colours): the mean of each pixel's camera samples.
//
// With adaptive sampling a pixel takes `samples`, then further batches of `samples` while
// the squared error the next batch is expected to remove, per plain sample's worth of rays,
// is above threshold^2, and it has fewer than max_samples: after n samples, with a batch of b,
// (V / n - V / (n + b)) / c, c its rays per sample so far over 1 + the lights' samples (a camera
// ray meeting a lit surface, and its shadow rays). Stopping on what the next batch buys rather
// than on the error left spends the rays where they lower the image's total squared error
// most: a pixel's count grows as its standard deviation over the square root of its cost, not
// as its variance. V is a variance per channel (averaged over the three) that pools the
// pixel's own sample variance with a prior from its 3 x 3 neighbourhood's first batches:
// V = (n * own + w * prior) / (n + w), w = samples^2 / n, the prior being the largest, over the
// neighbours, of their own first-batch variance and of a quarter of the squared difference of
// their mean from this pixel's. So a pixel whose first samples happen to agree still refines
// when an edge or a noisy neighbour says it may not be smooth, and its own samples take over
// as they grow. The neighbours' first batches are pure functions of their coordinates, and a
// pixel's ray counts of its own samples, so the estimate stays a pure function of the pixel.
//
// Returns false, with `out` incomplete, when `cancel` was set: it is checked before each row
// of blocks, and `tracer` (made with the same flag) reads it every few thousand rays.
bool estimate_area(const WorldData& world, Tracer& tracer, const Region& area,
                   const std::atomic<bool>* cancel, Color* out);

}  // namespace tessera::detail
