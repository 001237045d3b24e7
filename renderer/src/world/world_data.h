// What a World holds: the scene flattened into arrays the tracer reads, in BVH order.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "tessera/scene.h"
#include "tessera/world.h"
#include "world/aabb.h"
#include "world/bvh4.h"
#include "world/camera.h"
#include "world/large_allocator.h"
#include "world/light_buffer.h"
#include "world/plane_shape.h"
#include "world/polygon_shape.h"
#include "world/sphere_shape.h"
#include "world/texture.h"
#include "world/triangle4.h"

namespace tessera::detail {

// A primitive: its kind in the top two bits, its index in that kind's array below. As a BVH
// item, a triangle names a block of four (WorldData::triangle_blocks); in a Hit, one triangle
// (WorldData::triangle_info). Planes are never BVH items; their kind names them where any
// primitive may be meant.
enum class PrimKind : std::uint32_t { triangle = 0, sphere = 1, polygon = 2, plane = 3 };
struct PrimRef {
    static constexpr std::uint32_t kIndexBits = 30;
    static constexpr std::uint32_t kIndexMask = (1u << kIndexBits) - 1;
    std::uint32_t bits;

    static PrimRef make(PrimKind kind, std::uint32_t index) {
        return {static_cast<std::uint32_t>(kind) << kIndexBits | index};
    }
    PrimKind kind() const { return static_cast<PrimKind>(bits >> kIndexBits); }
    std::uint32_t index() const { return bits & kIndexMask; }
};

inline constexpr std::uint32_t kNoNormals = 0xffffffffu;
inline constexpr std::uint32_t kNoUvs = 0xffffffffu;

// Per triangle, what shading needs but the intersection test does not (kept apart, so the
// triangles the traversal reads stay dense).
struct TriangleInfo {
    std::uint32_t material;
    std::uint32_t normals;  // index into WorldData::normal_corners, or kNoNormals
    std::uint32_t object;   // index of the scene object it came from
    std::uint32_t slot;     // 4 * block + lane in WorldData::triangle_blocks
};

struct LightSource {
    bool area = false;
    Vec3 position;  // point light; for an area light its corner
    Vec3 edge_u, edge_v;
    Color power;  // colour * intensity / samples: what each shadow ray carries
    std::uint32_t samples = 1;
    // Adaptive area light: the side of the grid of probe rays (its corners on the light's),
    // 0 for none. See Tracer::direct.
    std::uint32_t probe_side = 0;
};

struct WorldData {
    ImageSpec image;
    Camera camera;
    RenderSettings settings;
    Color ambient;

    std::vector<Material> materials;  // index 0 is the default material
    // Where a scene has textures: per material, its index in `textures` or kNoTexture (empty
    // without any, so that an untextured scene's shading tests one thing).
    std::vector<WorldTexture> textures;
    std::vector<std::uint32_t> material_texture;
    // Where a mesh has texture coordinates: the pool of them, and per triangle (as
    // triangle_info) the three of its corners, kNoUvs for a triangle without; empty without.
    std::vector<std::array<double, 2>> uvs;
    std::vector<std::array<std::uint32_t, 3>> triangle_uvs;
    std::vector<LightSource> lights;

    LargeVector<Triangle4> triangle_blocks;
    std::vector<Vec3> anchors;  // per object with triangles: what its blocks are relative to
    LargeVector<TriangleInfo> triangle_info;
    // Smooth triangles' normals: unit normals, shared by the triangles of a mesh as its
    // vertices share them, and per smooth triangle the three of its corners.
    LargeVector<Vec3> unit_normals;
    LargeVector<std::array<std::uint32_t, 3>> normal_corners;
    std::vector<SphereShape> spheres;
    std::vector<std::uint32_t> sphere_material;
    std::vector<PolygonShape> polygons;
    std::vector<std::uint32_t> polygon_material;
    std::vector<Point2D> polygon_vertices;
    std::vector<PlaneShape> planes;  // not in the BVH: unbounded, tested directly
    std::vector<std::uint32_t> plane_material;

    Bvh4 bvh;
    LargeVector<PrimRef> items;  // the leaves' items, each leaf a range of them
    // Per item, a box that holds every hit its test can report (its rounding included);
    // kept only on worlds of at most kCullMaxItems items, for bundle_cull.h.
    std::vector<Aabb> item_bounds;
    // Per light: a point light's light buffer where there are item boxes (light_buffer.h).
    std::vector<LightBuffer> light_buffers;
    // Where there are item boxes: per item, the mask of the items whose boxes touch its box
    // (itself included; bundle_cull.h, item_neighbourhoods), and per sphere its item.
    std::vector<std::uint64_t> item_neighbours;
    std::vector<std::uint32_t> sphere_item;

    WorldInfo info;

    // The unit normals at the corners of a smooth triangle (TriangleInfo::normals).
    std::array<Vec3, 3> corner_normals(std::uint32_t normals) const {
        const auto& c = normal_corners[normals];
        return {unit_normals[c[0]], unit_normals[c[1]], unit_normals[c[2]]};
    }
};

}  // namespace tessera::detail
