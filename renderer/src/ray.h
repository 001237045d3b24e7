// Rays, and the per-ray constants that box and triangle tests share.
#pragma once

#include <utility>

#include "tessera/vec3.h"

namespace tessera::detail {

struct Ray {
    Vec3 origin;
    Vec3 dir;  // unit length
};

// A ray prepared for traversal: reciprocal direction for the slab test and the shear that
// makes the direction the +z axis for the watertight triangle test (Woop, Benthin, Wald 2013).
struct TraversalRay {
    Vec3 origin;
    Vec3 dir;
    Vec3 inv_dir;
    int dir_negative[3];
    int kx, ky, kz;  // permuted axes: kz is the dominant axis of the direction
    double sx, sy, sz;

    explicit TraversalRay(const Ray& r) : origin(r.origin), dir(r.dir) {
        inv_dir = {1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z};
        for (int i = 0; i < 3; ++i)
            dir_negative[i] = inv_dir[i] < 0;
        kz = max_dimension(dir);
        kx = kz == 2 ? 0 : kz + 1;
        ky = kx == 2 ? 0 : kx + 1;
        if (dir[kz] < 0) std::swap(kx, ky);  // keep the winding, so the sign tests hold
        sz = inv_dir[kz];
        sx = dir[kx] * sz;
        sy = dir[ky] * sz;
    }
};

}  // namespace tessera::detail
