// A point light's light buffer (Haines and Greenberg, "The Light Buffer: A Shadow-Testing
// Accelerator", IEEE CG&A, 1986): a cube of direction cells around the light, each with the
// items that a point seen from the light in one of its directions may belong to. A shadow ray
// toward the light tests only the items of the cell its shading point lies in, instead of
// walking the BVH and testing every item it passes: on a scene of a few objects that walk and
// those misses were most of a point light's shadow ray.
//
// The answer for each ray is exactly the full search's: every item the ray can meet is in
// its cell (below), and what a ray finds does not depend on the order or on the misses
// (TransmittanceSearch sorts its crossings).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "tessera/vec3.h"
#include "world/aabb.h"

namespace tessera::detail {

class LightBuffer {
  public:
    // Cells per side of each of the cube's six faces: 6 x 32 x 32 masks, 48 KiB a light.
    static constexpr int kSide = 32;
    // Most point lights of one world with a buffer: lights are bounded only by the size of
    // the scene, and a million of them must not take 48 GB; the lights past these walk the
    // BVH as before.
    static constexpr std::size_t kMaxLights = 64;

    LightBuffer() = default;  // answers nothing
    // The buffer of a light at `light` over items with the boxes `item_bounds` (at most 64:
    // a cell is a bit mask); none for no boxes.
    LightBuffer(const Vec3& light, const std::vector<Aabb>& item_bounds);

    // Into `mask`, bit i for every item a shadow ray toward the light may meet when it
    // starts within `slack` of `point` and runs along the direction from `point` to the
    // light. False where the buffer cannot say: it has no cells, or `slack` is beyond the
    // margin its cells were widened by.
    bool candidates(const Vec3& point, double slack, std::uint64_t& mask) const;
    // The memory it holds beyond its own object.
    std::size_t heap_bytes() const { return cells_.capacity() * sizeof(std::uint64_t); }

  private:
    Vec3 light_;
    double near_ = 0;                   // items closer to the light than this: in every cell
    std::uint64_t near_items_ = 0;      // those items
    std::vector<std::uint64_t> cells_;  // [face][v][u], face = 2 * axis + (negative side)
};

}  // namespace tessera::detail
