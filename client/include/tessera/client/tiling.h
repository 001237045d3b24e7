// How large a distributed render's tiles are: enough tiles for the slots to balance (several
// waves), few enough that each tile's fixed cost (a request, a PNG, a decode) stays small next
// to tracing it. docs/distributed.md, "Tiling", gives the rule and its numbers.
#pragma once

#include <cstdint>

namespace tessera::client {

// What a server says of a scene that bears on how long its pixels take.
struct SceneCost {
    int width = 0, height = 0;  // of the region to render
    int samples = 1;            // camera samples a pixel
    int light_samples = 1;      // shadow rays a hit: one a point light, `samples` an area light
    std::uint64_t triangles = 0;
};

// The tile side in pixels for `slots` requests in flight (at least 1).
int auto_tile_size(const SceneCost& cost, int slots);

}  // namespace tessera::client
