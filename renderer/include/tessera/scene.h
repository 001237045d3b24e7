// The scene model: plain values, one field per key of the scene format (docs/scene-format.md),
// with the format's defaults as field initialisers. Parsing fills it; validate() checks it;
// World builds the traceable form from it.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "tessera/vec3.h"

namespace tessera {

struct ImageSpec {
    int width = 640;
    int height = 480;
};

struct CameraSpec {
    Vec3 position{0, 0, -5};
    Vec3 look_at{0, 0, 0};
    Vec3 up{0, 1, 0};
    double fov = 60;  // vertical field of view, degrees, in (0, 180)
};

enum class SamplerKind { random, stratified, sobol };
enum class Transfer { srgb, linear };

struct AdaptiveSpec {
    double threshold = 0.01;  // stop once the pixel's standard error falls to this
    int max_samples = 64;     // never more camera samples than this per pixel
};

struct RenderSettings {
    int max_depth = 5;  // a child ray is spawned only while depth < max_depth
    int samples = 1;    // camera samples per pixel; 1 means the pixel centre
    SamplerKind sampler = SamplerKind::stratified;
    std::optional<AdaptiveSpec> adaptive;  // absent: a fixed count
    std::uint64_t seed = 0;
    Color background{0, 0, 0};
    double min_weight = 0.001;  // child rays lighter than this are not traced
    Transfer transfer = Transfer::srgb;
    // The SPD test procedure's rule 8: every hit on a transparent surface spawns a reflected
    // ray too, whatever its weight (docs/nff.md). Set by spd_procedure() only; not in JSON.
    bool spd_rays = false;
};

struct CheckerPattern {
    Color color{0, 0, 0};  // the second colour, alternating with the material's
    double size = 1;       // side of the cubes
};

struct Material {
    Color color{1, 1, 1};
    double diffuse = 1;
    double specular = 0;
    double shininess = 32;
    double reflectivity = 0;
    double transparency = 0;
    double ior = 1;
    std::optional<CheckerPattern> pattern;
    // Key into Scene::textures ("" for none): the colour is multiplied by the texture's, at the
    // surface's texture coordinates (a mesh's vt).
    std::string texture;
};

// An image a material is textured with (a JSON material's "texture", an MTL map_Kd), decoded:
// 8-bit sRGB texels, three a texel, row 0 at the top as the file stores it.
struct Texture {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgb;  // width * height * 3
};

// How an object names its material: nothing (the default material), a name from
// Scene::materials, or a material given inline.
using MaterialRef = std::variant<std::monostate, std::string, Material>;

struct PointLight {
    Vec3 position;
    Color color{1, 1, 1};
    double intensity = 1;
};

// The parallelogram corner + a * edge_u + b * edge_v, a, b in [0, 1].
struct RectLight {
    Vec3 corner;
    Vec3 edge_u;
    Vec3 edge_v;
    Color color{1, 1, 1};
    double intensity = 1;  // the total, shared among the samples
    int samples = 16;      // shadow rays per shading point
    // Adaptive shadow rays, level 0 to 4: first a (2^level + 1)^2 grid of probe rays over the
    // light; only when they disagree are the `samples` traced. Absent: always the samples.
    std::optional<int> adaptive;
};

using Light = std::variant<PointLight, RectLight>;

struct Sphere {
    Vec3 center;
    double radius = 1;
    MaterialRef material;
};

struct Plane {
    Vec3 point{0, 0, 0};
    Vec3 normal{0, 1, 0};
    MaterialRef material;
};

struct Polygon {
    std::vector<Vec3> vertices;  // counter-clockwise seen from the front
    MaterialRef material;
};

struct Triangle {
    std::array<Vec3, 3> vertices;
    std::optional<std::array<Vec3, 3>> normals;  // per vertex, for smooth shading
    MaterialRef material;
};

struct MeshTransform {
    Vec3 scale{1, 1, 1};
    Vec3 rotate{0, 0, 0};  // degrees about x, then y, then z
    Vec3 translate{0, 0, 0};
};

using Index3 = std::array<std::uint32_t, 3>;

// A triangle mesh, from inline arrays or from OBJ text (already read into these arrays).
struct Mesh {
    std::vector<Vec3> positions;
    std::vector<Index3> triangles;  // indices into positions
    std::vector<Vec3> normals;
    // Per triangle, indices into normals; empty when normals are per position (inline form)
    // or absent. From OBJ, a triangle without normals has kNoNormals here.
    std::vector<Index3> normal_indices;
    // Texture coordinates (OBJ `vt`), and per triangle indices into them like normal_indices
    // (kNoNormals for a triangle whose corners carry none); both empty without any.
    std::vector<std::array<double, 2>> uvs;
    std::vector<Index3> uv_indices;
    // From OBJ: the `mtllib` files named, the `usemtl` names, and per triangle an index into
    // material_names (kNoMaterial before the first usemtl); all empty when the file names none.
    std::vector<std::string> mtllibs;
    std::vector<std::string> material_names;
    std::vector<std::uint32_t> triangle_materials;
    // Per material_names, its material as the mtllib files define it; empty when none were
    // read (then every triangle takes `material`). A `material` given in the scene overrides.
    std::vector<Material> materials;
    MeshTransform transform;
    MaterialRef material;
    bool from_obj = false;  // for error messages: where the triangles came from

    static constexpr std::uint32_t kNoNormals = 0xffffffffu;
    static constexpr std::uint32_t kNoMaterial = 0xffffffffu;
};

using Object = std::variant<Sphere, Plane, Polygon, Triangle, Mesh>;

// Something reading changed or left out of what the user sent (a normal replaced, a statement
// ignored), named by its place: the CLI prints it on stderr, the server answers it; never
// dropped silently.
struct SceneWarning {
    std::string path;     // JSON Pointer of the object it concerns ("" for the whole scene)
    std::string message;  // what and where, e.g. "line 1560: normal of zero length, ..."
};

struct Scene {
    ImageSpec image;
    CameraSpec camera;
    RenderSettings render;
    Color ambient{0, 0, 0};
    std::map<std::string, Material> materials;
    std::vector<Light> lights;
    std::vector<Object> objects;
    // The images materials name (Material::texture), by their path relative to the scene.
    std::map<std::string, Texture> textures;
    std::vector<SceneWarning> warnings;
};

// Number of triangles the scene makes (meshes, triangles, and polygons as n - 2 each): the
// measure of its size that limits are written in.
std::uint64_t triangle_count(const Scene& scene);

}  // namespace tessera
