// The items an area light's shadow rays from one surface point may meet: those whose boxes
// touch the pyramid from the point to the light's rectangle. A light's many shadow rays from
// one point then test only these few items, instead of each walking the BVH and testing every
// item it passes: on a scene of a few objects (where packets do not pay, traversal.h) most of
// a shadow ray's time went to that walk and to items it missed.
//
// The answer for each ray is exactly the full search's: the cull is conservative (every item
// a ray can meet is kept), and what a ray finds does not depend on the order or on the
// misses (TransmittanceSearch sorts its crossings).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "tessera/vec3.h"
#include "world_data.h"

namespace tessera::detail {

// Worlds of at most this many BVH items keep their items' boxes (WorldData::item_bounds),
// for this cull: on larger ones the packets share the walk instead, and the boxes would
// only cost memory.
inline constexpr std::size_t kCullMaxItems = 64;
static_assert(kCullMaxItems <= 64, "a light buffer's cell is a 64-bit mask of items");

// Into `out` (cleared first), the indices into w.items of the items that a shadow ray may
// meet on its way from within `slack` of `point` toward a point of the area light's
// rectangle. Returns false, `out` left empty, where there is nothing to cull by: the world
// keeps no item boxes, or the point lies in the light's plane (no pyramid). The caller then
// traces as usual.
bool items_toward_light(const WorldData& w, const Vec3& point, double slack,
                        const LightSource& light, std::vector<std::uint32_t>& out);

}  // namespace tessera::detail
