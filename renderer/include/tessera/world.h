// The render-ready form of a scene: flattened primitives, resolved materials, lights and the
// acceleration structure. Built once, immutable, shared by every thread that traces it.
#pragma once

#include <cstdint>
#include <memory>

#include "tessera/scene.h"
#include "tessera/validate.h"

namespace tessera {

namespace detail {
struct WorldData;  // the renderer's own view (renderer/src/world/world_data.h)
}

struct WorldInfo {
    std::uint64_t triangles = 0;          // after dropping degenerate ones
    std::uint64_t triangles_dropped = 0;  // zero-area triangles of meshes, not traced
    // Triangles whose vertex normals could not shade (zero, not finite, or squeezed to nothing
    // by the transform), shaded with their geometric normal instead.
    std::uint64_t normals_replaced = 0;
    std::uint64_t primitives = 0;  // everything in the BVH (planes are apart)
    std::uint64_t bvh_nodes = 0;
    std::uint64_t bvh_bytes = 0;  // nodes and primitive references
    // Everything the World holds in memory: every array at its capacity (a huge-page
    // mapping at its mapped size), the BVH included; what a cache of Worlds must count.
    std::uint64_t bytes = 0;
    double build_ms = 0;  // Scene -> World, BVH included
};

class World {
  public:
    // Builds the world on at most `threads` threads, the calling one included (0: the BVH
    // build's default, twice the hardware threads); the world is the same whatever the count.
    // Throws SceneException if the scene breaks a rule of validate(): the World is the gate
    // for a Scene from anywhere, a parser's or one built in code.
    explicit World(const Scene& scene, int threads = 0);
    // The same for a scene already validated (the parsers' ValidScene): not checked again.
    explicit World(const ValidScene& scene, int threads = 0);
    ~World();
    World(World&&) noexcept;
    World& operator=(World&&) noexcept;

    const WorldInfo& info() const;
    const ImageSpec& image() const;

    const detail::WorldData& data() const { return *data_; }

  private:
    void build(const Scene& scene, int threads);  // of a valid scene

    std::unique_ptr<const detail::WorldData> data_;
};

}  // namespace tessera
