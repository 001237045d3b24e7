// How a render's region is cut into tiles, the unit of work of threads, callbacks and servers.
#pragma once

#include <vector>

#include "tessera/region.h"

namespace tessera {

// The tiles a render of `region` is cut into: squares of side `tile_size` (clipped at the
// region's right and bottom edges), in rows from the top-left. A tile callback sees them.
std::vector<Region> plan_tiles(const Region& region, int tile_size);

}  // namespace tessera
