#include "tessera/tiles.h"

#include <algorithm>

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
