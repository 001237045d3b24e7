// The two questions the tracer asks of a world: what does a ray hit first, and how much light
// gets through along a shadow ray.
#pragma once

#include <cstdint>

#include "core/ray.h"
#include "trace/surface.h"
#include "trace/traversal.h"
#include "world/world_data.h"

namespace tessera::detail {

struct Hit {
    double t = 0;
    PrimRef prim{0};                // planes, too, which are not BVH items
    double b0 = 0, b1 = 0, b2 = 0;  // triangle barycentrics
};

// The closest hit at t > 0 (the ray starts at an offset origin, never on a surface).
bool closest_hit(const WorldData& world, const Ray& ray, Hit& hit);

// closest_hit() for a ray that leaves the sphere of item `sphere_item` (Surface::sphere_item)
// inward: the same answer, from the sphere, the items whose boxes touch its box and the
// planes, where the ray starts in the sphere's box and meets the sphere (bundle_cull.h);
// otherwise from the whole world.
bool closest_hit_from_inside(const WorldData& world, const Ray& ray, std::uint32_t sphere_item,
                             Hit& hit);

// The closest hits of `count` (at most kPacketSize) rays, found[i] telling whether ray i hit
// anything: the same answers as closest_hit() ray by ray. Coherent rays (a block of camera
// rays) share the work of the upper tree; incoherent ones fall back to one ray at a time.
void closest_hits(const WorldData& world, const Ray* rays, int count, Hit* hits, bool* found);

// The surface at a hit of `ray`, with its point recomputed from the primitive itself (not
// from origin + t * direction, whose error grows with the length of the ray).
Surface surface_at(const WorldData& world, const Ray& ray, const Hit& hit);

// Whether any surface lies on the ray in (0, tmax): the shadow test when every material is
// opaque, where transmittance() would give exactly 0 or 1.
bool occluded(const WorldData& world, const Ray& ray, double tmax);

// occluded() for `count` (at most kPacketSize) rays, each with its own limit: the same
// answers, sharing the traversal when the rays are coherent (shadow rays of neighbouring
// points toward one light).
void occluded(const WorldData& world, const Ray* rays, const double* tmax, int count, bool* out);

// An opaque primitive that blocked a recent shadow ray toward the same light: shadow rays from
// nearby points are likely blocked by it too, and testing it first spares the traversal.
// Only the speed depends on it: whichever opaque surface is found, the answer is 0.
struct BlockerHint {
    bool valid = false;
    PrimRef blocker{0};
};

// The shadow factor of the scene format: what fraction of light travels from the ray's origin
// to distance `tmax`. 0 behind an opaque surface; otherwise the product of transparency times
// surface colour over every surface crossing on the way.
Color transmittance(const WorldData& world, const Ray& ray, double tmax, BlockerHint& hint);

// transmittance() where only the items w.items[items[0 .. count - 1]] can lie on the ray (and
// the planes): the same answer, from those items alone (bundle_cull.h).
Color transmittance(const WorldData& world, const Ray& ray, double tmax, BlockerHint& hint,
                    const std::uint32_t* items, std::size_t count);

// transmittance() for `count` (at most kPacketSize) rays, each with its own limit: the same
// answers, sharing the traversal when the rays are coherent (the shadow rays of one point
// toward the samples of an area light).
void transmittance(const WorldData& world, const Ray* rays, const double* tmax, int count,
                   BlockerHint& hint, Color* out);

}  // namespace tessera::detail
