#include "tessera/client/tiling.h"

#include <algorithm>
#include <cmath>

namespace tessera::client {
namespace {

// Measured on this project's servers (bench/scaling.py, one render thread): a tile request's
// fixed cost is about 1 ms, and a whitted pixel (1 sample, 2 point lights, mirrors and glass)
// about 0.5 us, 0.3 us a cost unit below. A tile should trace for 30 fixed costs or more, so
// that they stay under about 3% of the time.
constexpr double kSecondsPerUnit = 0.3e-6;
constexpr double kMinTileSeconds = 0.03;
// At least 4 waves, so that the slots idle at the end for about a quarter of one tile's
// time each, whatever the cost estimate missed (an area light's samples, say: the server
// says how many lights, not how many shadow rays each casts). At most 8: more only add
// requests.
constexpr int kMinWaves = 4, kMaxWaves = 8;
// 64 x 64 pixels: below it, a request's fixed cost weighs even for a costly pixel.
constexpr double kMinTilePixels = 64 * 64;
constexpr int kMinSide = 16, kMaxSide = 1024;

}  // namespace

int auto_tile_size(const SceneCost& cost, int slots) {
    slots = std::max(slots, 1);
    const double pixels = static_cast<double>(std::max(cost.width, 1)) * std::max(cost.height, 1);
    // A pixel's work in units of one camera ray with one shadow ray: its samples, each with
    // its shadow rays, and a little more for a deep BVH (log2 of the triangles).
    const double depth = cost.triangles > 1 ? std::log2(static_cast<double>(cost.triangles)) : 0;
    const double unit = std::max(1, cost.samples) * (1.0 + std::max(1, cost.light_samples)) / 2 *
                        (1.0 + depth / 40);
    const double by_cost = pixels * unit * kSecondsPerUnit / kMinTileSeconds;
    // As many tiles as the cost allows, within the waves; then none under the pixel floor
    // (a small image gets fewer tiles than slots, or one).
    double tiles = std::clamp(by_cost, static_cast<double>(kMinWaves) * slots,
                              static_cast<double>(kMaxWaves) * slots);
    tiles = std::max(1.0, std::min(tiles, pixels / kMinTilePixels));
    const int side = static_cast<int>(std::ceil(std::sqrt(pixels / tiles)));
    // Whole multiples of 8, never larger than the image needs.
    const int rounded = (side + 7) / 8 * 8;
    const int largest = std::max(cost.width, cost.height);
    return std::clamp(std::min(rounded, std::max(largest, kMinSide)), kMinSide, kMaxSide);
}

}  // namespace tessera::client
