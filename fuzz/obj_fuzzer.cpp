// libFuzzer target: the Wavefront OBJ reader (the `obj` form of a mesh), read_obj(), on any
// bytes; a mesh it returns is put into a scene and must index only what it has.
#include <cstdint>
#include <string_view>

#include "scene/obj_reader.h"
#include "scene_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto mesh = tessera::detail::read_obj(text);
    if (!mesh) {
        FUZZ_CHECK(!mesh.error().message.empty());
        FUZZ_CHECK(mesh.error().line >= 1);
        return 0;
    }
    const tessera::Mesh& m = *mesh;
    FUZZ_CHECK(m.from_obj);
    FUZZ_CHECK(m.normal_indices.empty() || m.normal_indices.size() == m.triangles.size());
    for (const tessera::Index3& t : m.triangles) {
        for (const std::uint32_t i : t)
            FUZZ_CHECK(i < m.positions.size());
    }
    for (const tessera::Index3& t : m.normal_indices) {
        for (const std::uint32_t i : t)
            FUZZ_CHECK(i == tessera::Mesh::kNoNormals || i < m.normals.size());
    }
    // In a scene, the mesh is either refused by the validator or built.
    tessera::Scene scene;
    scene.objects.emplace_back(std::move(mesh).value());
    if (!tessera::validate(scene)) tessera::fuzz::check_accepted_scene(scene);
    return 0;
}
