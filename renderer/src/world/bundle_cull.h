// Bundles of rays that leave one point together, and the few items they may meet: the shadow
// rays of an area light from one shading point, the camera rays of a pixel block. The items
// are those whose boxes touch the pyramid that holds the bundle; each ray of it then tests
// only these, instead of walking the BVH and testing every item it passes. On a scene of a
// few objects (where packets do not pay, traversal.h) that walk and those misses were most
// of a ray's time.
//
// The answer for each ray is exactly the full search's: the cull is conservative (every item
// a ray can meet is kept), and what a ray finds does not depend on the order or on the
// misses (the searches of intersect.cpp sort their crossings and break ties by primitive).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/ray.h"
#include "tessera/vec3.h"
#include "world/world_data.h"

namespace tessera::detail {

// Worlds of at most this many BVH items keep their items' boxes (WorldData::item_bounds),
// for these culls and the light buffers: on larger ones the packets share the walk instead,
// and the boxes would only cost memory.
inline constexpr std::size_t kCullMaxItems = 64;
static_assert(kCullMaxItems <= 64, "a light buffer's cell is a 64-bit mask of items");

// Fewest rays of a bundle for which culling the items first pays: the cull costs a box test
// per item, about what one ray's walk through a small BVH costs (measured with an area
// light: 4 shadow rays a point even, 16 1.4x faster, 64 1.6x).
inline constexpr int kCullMinRays = 4;

// Some of a world's items, by their indices into WorldData::items.
struct ItemList {
    std::uint32_t item[kCullMaxItems];
    std::size_t count = 0;
};

// The items of a mask (bit i for item i, as a light buffer's cell holds them), in order.
inline void items_of(std::uint64_t mask, ItemList& out) {
    out.count = 0;
    for (; mask != 0; mask &= mask - 1)
        out.item[out.count++] = static_cast<std::uint32_t>(__builtin_ctzll(mask));
}

// Into `out` (cleared first), the indices into w.items of the items that a shadow ray may
// meet on its way from within `slack` of `point` toward a point of the area light's
// rectangle, aimed from `point`. Returns false, `out` left empty, where there is nothing to
// cull by: the world keeps no item boxes, or the point lies in the light's plane (no
// pyramid). The caller then traces as usual.
bool items_toward_light(const WorldData& w, const Vec3& point, double slack,
                        const LightSource& light, ItemList& out);

// The same for `count` rays from one origin (the camera rays of a block), which may meet an
// item anywhere ahead: false where the world keeps no boxes, the origins differ, or the rays
// spread too wide for one pyramid.
bool items_along(const WorldData& w, const Ray* rays, int count, ItemList& out);

// A ray that starts inside the box of item k and meets k at t meets nothing else before t
// but items whose boxes touch k's: the stretch of the ray up to t lies in k's box (both ends
// do, and a box is convex), and every hit an item's test reports lies in its box. So a ray
// leaving a sphere inward (refracted into glass, reflected inside it) need test only the
// sphere, its neighbours and the planes, once it is known to meet the sphere.
//
// Per item, the mask of the items whose boxes, each grown by kMargin of its coordinates'
// size (on top of the tests' rounding, which the boxes hold already), touch its own, itself
// included; none for no boxes.
std::vector<std::uint64_t> item_neighbourhoods(const std::vector<Aabb>& item_bounds);
// Whether `p` lies in the grown box of item `item` (the box the neighbourhoods were made of).
bool in_item_box(const WorldData& w, std::uint32_t item, const Vec3& p);

}  // namespace tessera::detail
