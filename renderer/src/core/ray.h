// Rays.
#pragma once

#include "tessera/vec3.h"

namespace tessera::detail {

struct Ray {
    Vec3 origin;
    Vec3 dir;  // unit length
};

}  // namespace tessera::detail
