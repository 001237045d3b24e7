// What a render counts: its rays of each kind, samples and time (RenderResult::stats).
#pragma once

#include <cstdint>

namespace tessera {

struct RenderStats {
    double ms = 0;                  // wall time of tracing, threads included
    std::uint64_t samples = 0;      // camera samples taken (adaptive ones included)
    std::uint64_t camera_rays = 0;  // equal to samples
    std::uint64_t camera_hits = 0;  // camera rays that hit a surface
    std::uint64_t shadow_rays = 0;
    std::uint64_t reflection_rays = 0;  // total internal reflection included
    std::uint64_t refraction_rays = 0;
    std::uint64_t triangles_dropped = 0;  // degenerate triangles of the scene, not traced
    std::uint64_t normals_replaced = 0;   // triangles shaded flat, their normals unusable
    int threads = 0;                      // threads that traced (never more than tiles)

    std::uint64_t rays() const {
        return camera_rays + shadow_rays + reflection_rays + refraction_rays;
    }
    RenderStats& operator+=(const RenderStats& o);
};

}  // namespace tessera
