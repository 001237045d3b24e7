// The texture's colour at a shading point: the factor a textured material's colour takes.
#pragma once

#include "trace/surface.h"
#include "world/world_data.h"

namespace tessera::detail {

// White where the surface's material has no texture; else the texture at the point's texture
// coordinates, interpolated from the triangle's corners by the hit's barycentrics. A surface
// without them (not a mesh triangle, or one without vt) shows the material's colour alone.
inline Color texture_color(const WorldData& w, const Surface& s) {
    const std::uint32_t texture = w.material_texture[s.material];
    if (texture == kNoTexture || s.triangle == Surface::kNoSurfaceTriangle ||
        w.triangle_uvs.empty()) {
        return {1, 1, 1};
    }
    const auto& corners = w.triangle_uvs[s.triangle];
    if (corners[0] == kNoUvs) return {1, 1, 1};
    const auto& a = w.uvs[corners[0]];
    const auto& b = w.uvs[corners[1]];
    const auto& c = w.uvs[corners[2]];
    const double b0 = 1 - s.b1 - s.b2;
    return w.textures[texture].at(b0 * a[0] + s.b1 * b[0] + s.b2 * c[0],
                                  b0 * a[1] + s.b1 * b[1] + s.b2 * c[1]);
}

}  // namespace tessera::detail
