// The two questions the tracer asks of a world: what does a ray hit first, and how much light
// gets through along a shadow ray.
#pragma once

#include <cstdint>

#include "ray.h"
#include "surface.h"
#include "world_data.h"

namespace tessera::detail {

struct Hit {
    double t = 0;
    bool plane = false;             // planes are not BVH items
    std::uint32_t index = 0;        // the plane's index, or the item's PrimRef bits
    double b0 = 0, b1 = 0, b2 = 0;  // triangle barycentrics
};

// The closest hit at t > 0 (the ray starts at an offset origin, never on a surface).
bool closest_hit(const WorldData& world, const Ray& ray, Hit& hit);

// The surface at a hit of `ray`, with its point recomputed from the primitive itself (not
// from origin + t * direction, whose error grows with the length of the ray).
Surface surface_at(const WorldData& world, const Ray& ray, const Hit& hit);

// The shadow factor of the scene format: what fraction of light travels from the ray's origin
// to distance `tmax`. 0 behind an opaque surface; otherwise the product of transparency times
// surface colour over every surface crossing on the way.
Color transmittance(const WorldData& world, const Ray& ray, double tmax);

}  // namespace tessera::detail
