#include "tessera/scene_json.h"

#include <array>
#include <string>
#include <string_view>

#include "scene/json_reader.h"
#include "scene/obj_reader.h"
#include "tessera/validate.h"

namespace tessera {
namespace {

using detail::JsonCursor;
using detail::JsonError;
using Keys = std::span<const std::string_view>;

// Each table of names lists its values in the same order as the enum array beside it.
constexpr std::array<std::string_view, 3> kSamplerNames{"random", "stratified", "sobol"};
constexpr std::array kSamplers{SamplerKind::random, SamplerKind::stratified, SamplerKind::sobol};
constexpr std::array<std::string_view, 2> kTransferNames{"srgb", "linear"};
constexpr std::array kTransfers{Transfer::srgb, Transfer::linear};
constexpr std::array<std::string_view, 1> kPatternNames{"checker"};

enum LightKind { kPoint, kRect };
constexpr std::array<std::string_view, 2> kLightNames{"point", "rect"};
constexpr std::array<std::string_view, 4> kPointLightKeys{"type", "position", "color", "intensity"};
constexpr std::array<std::string_view, 8> kRectLightKeys{
    "type", "corner", "edge_u", "edge_v", "color", "intensity", "samples", "adaptive"};
constexpr std::array<std::string_view, 9> kAnyLightKeys{
    "type", "position", "corner", "edge_u", "edge_v", "color", "intensity", "samples", "adaptive"};

enum ObjectKind { kSphere, kPlane, kPolygon, kTriangle, kMesh };
constexpr std::array<std::string_view, 5> kObjectNames{"sphere", "plane", "polygon", "triangle",
                                                       "mesh"};
constexpr std::array<std::string_view, 4> kSphereKeys{"type", "center", "radius", "material"};
constexpr std::array<std::string_view, 4> kPlaneKeys{"type", "point", "normal", "material"};
constexpr std::array<std::string_view, 3> kPolygonKeys{"type", "vertices", "material"};
constexpr std::array<std::string_view, 4> kTriangleKeys{"type", "vertices", "normals", "material"};
constexpr std::array<std::string_view, 7> kMeshKeys{"type", "positions", "triangles", "normals",
                                                    "obj",  "transform", "material"};
constexpr std::array<std::string_view, 12> kAnyObjectKeys{
    "type",     "material", "center",    "radius",    "point", "normal",
    "vertices", "normals",  "positions", "triangles", "obj",   "transform"};

// The kind named by the `type` member. When it is missing, a misspelt "type" is the likelier
// mistake, so the keys are first checked against those of every kind.
std::size_t read_kind(const JsonCursor& c, Keys names, std::string_view what, Keys any_keys) {
    if (!c.has("type")) c.expect_keys(any_keys);
    return c.at("type").choice(names, what);
}

ImageSpec read_image(const JsonCursor& c) {
    c.expect_keys({"width", "height"});
    ImageSpec image;
    c.optional("width", image.width);
    c.optional("height", image.height);
    return image;
}

CameraSpec read_camera(const JsonCursor& c) {
    c.expect_keys({"position", "look_at", "up", "fov"});
    CameraSpec camera;
    c.optional("position", camera.position);
    c.optional("look_at", camera.look_at);
    c.optional("up", camera.up);
    c.optional("fov", camera.fov);
    return camera;
}

AdaptiveSpec read_adaptive(const JsonCursor& c) {
    c.expect_keys({"threshold", "max_samples"});
    AdaptiveSpec adaptive;
    c.optional("threshold", adaptive.threshold);
    c.optional("max_samples", adaptive.max_samples);
    return adaptive;
}

RenderSettings read_render(const JsonCursor& c) {
    c.expect_keys({"max_depth", "samples", "sampler", "adaptive", "seed", "background",
                   "min_weight", "transfer"});
    RenderSettings render;
    c.optional("max_depth", render.max_depth);
    c.optional("samples", render.samples);
    if (auto s = c.find("sampler")) render.sampler = kSamplers[s->choice(kSamplerNames, "sampler")];
    if (auto a = c.find("adaptive")) render.adaptive = read_adaptive(*a);
    c.optional("seed", render.seed);
    c.optional("background", render.background);
    c.optional("min_weight", render.min_weight);
    if (auto t = c.find("transfer")) {
        render.transfer = kTransfers[t->choice(kTransferNames, "transfer")];
    }
    return render;
}

CheckerPattern read_pattern(const JsonCursor& c) {
    c.expect_keys({"type", "color", "size"});
    c.at("type").choice(kPatternNames, "pattern type");
    CheckerPattern pattern;
    c.optional("color", pattern.color);
    c.optional("size", pattern.size);
    return pattern;
}

Material read_material(const JsonCursor& c) {
    c.expect_keys({"color", "diffuse", "specular", "shininess", "reflectivity", "transparency",
                   "ior", "pattern"});
    Material m;
    c.optional("color", m.color);
    c.optional("diffuse", m.diffuse);
    c.optional("specular", m.specular);
    c.optional("shininess", m.shininess);
    c.optional("reflectivity", m.reflectivity);
    c.optional("transparency", m.transparency);
    c.optional("ior", m.ior);
    if (auto p = c.find("pattern")) m.pattern = read_pattern(*p);
    return m;
}

// Names are resolved by validate(), which sees the whole scene.
MaterialRef read_material_ref(const JsonCursor& object) {
    const auto c = object.find("material");
    if (!c) return std::monostate{};
    if (c->json().is_string()) return c->string();
    if (c->json().is_object()) return read_material(*c);
    c->fail("must be a material name or an object");
}

Light read_light(const JsonCursor& c) {
    if (read_kind(c, kLightNames, "light type", kAnyLightKeys) == kPoint) {
        c.expect_keys(kPointLightKeys);
        PointLight light;
        light.position = c.at("position").vec3();
        c.optional("color", light.color);
        c.optional("intensity", light.intensity);
        return light;
    }
    c.expect_keys(kRectLightKeys);
    RectLight light;
    light.corner = c.at("corner").vec3();
    light.edge_u = c.at("edge_u").vec3();
    light.edge_v = c.at("edge_v").vec3();
    c.optional("color", light.color);
    c.optional("intensity", light.intensity);
    c.optional("samples", light.samples);
    if (c.has("adaptive")) {
        int level = 0;
        c.optional("adaptive", level);
        light.adaptive = level;
    }
    return light;
}

// Exactly three points: a triangle's vertices or normals.
std::array<Vec3, 3> read_three(const JsonCursor& c, std::string_view what) {
    if (c.array_size() != 3) c.fail("must be an array of 3 " + std::string(what));
    const std::vector<Vec3> v = c.vec3_array();
    return {v[0], v[1], v[2]};
}

MeshTransform read_transform(const JsonCursor& c) {
    c.expect_keys({"scale", "rotate", "translate"});
    MeshTransform transform;
    if (auto s = c.find("scale")) {
        if (s->json().is_number()) {
            const double k = s->number();
            transform.scale = {k, k, k};
        } else if (s->json().is_array() && s->json().size() == 3) {
            transform.scale = s->vec3();
        } else {
            s->fail("must be a number or an array of 3 numbers");
        }
    }
    c.optional("rotate", transform.rotate);
    c.optional("translate", transform.translate);
    return transform;
}

Mesh read_mesh(const JsonCursor& c, int threads) {
    c.expect_keys(kMeshKeys);
    const bool has_obj = c.has("obj");
    if (has_obj == (c.has("positions") || c.has("triangles"))) {
        c.fail("must have either positions and triangles, or obj, not both");
    }
    Mesh mesh;
    if (has_obj) {
        if (auto n = c.find("normals")) {
            n->fail("goes with positions and triangles; in obj, normals are vn statements");
        }
        const JsonCursor obj = c.at("obj");
        auto read = detail::read_obj(obj.string(), threads);
        if (!read) {
            SceneError e = obj.error("line " + std::to_string(read.error().line) + ": " +
                                     read.error().message);
            e.line = read.error().line;
            throw JsonError(std::move(e));
        }
        mesh = std::move(read).value();
    } else {
        mesh.positions = c.at("positions").vec3_array();
        mesh.triangles = c.at("triangles").index3_array();
        if (auto n = c.find("normals")) mesh.normals = n->vec3_array();
    }
    if (auto t = c.find("transform")) mesh.transform = read_transform(*t);
    mesh.material = read_material_ref(c);
    return mesh;
}

Object read_object(const JsonCursor& c, int threads) {
    switch (read_kind(c, kObjectNames, "object type", kAnyObjectKeys)) {
        case kSphere: {
            c.expect_keys(kSphereKeys);
            Sphere sphere;
            sphere.center = c.at("center").vec3();
            sphere.radius = c.at("radius").number();
            sphere.material = read_material_ref(c);
            return sphere;
        }
        case kPlane: {
            c.expect_keys(kPlaneKeys);
            Plane plane;
            c.optional("point", plane.point);
            c.optional("normal", plane.normal);
            plane.material = read_material_ref(c);
            return plane;
        }
        case kPolygon: {
            c.expect_keys(kPolygonKeys);
            Polygon polygon;
            polygon.vertices = c.at("vertices").vec3_array();
            polygon.material = read_material_ref(c);
            return polygon;
        }
        case kTriangle: {
            c.expect_keys(kTriangleKeys);
            Triangle triangle;
            triangle.vertices = read_three(c.at("vertices"), "vertices");
            if (auto n = c.find("normals")) triangle.normals = read_three(*n, "normals");
            triangle.material = read_material_ref(c);
            return triangle;
        }
        default:
            return read_mesh(c, threads);
    }
}

Scene read_scene(const JsonCursor& c, int threads) {
    c.expect_keys({"image", "camera", "render", "ambient", "materials", "lights", "objects"});
    Scene scene;
    if (auto image = c.find("image")) scene.image = read_image(*image);
    if (auto camera = c.find("camera")) scene.camera = read_camera(*camera);
    if (auto render = c.find("render")) scene.render = read_render(*render);
    c.optional("ambient", scene.ambient);
    if (auto materials = c.find("materials")) {
        for (const auto& [name, value] : materials->object()) {
            const JsonCursor m(value, detail::pointer_append(materials->pointer(), name));
            scene.materials.emplace(name, read_material(m));
        }
    }
    if (auto lights = c.find("lights")) {
        const std::size_t n = lights->array_size();
        scene.lights.reserve(n);
        for (std::size_t i = 0; i < n; ++i)
            scene.lights.push_back(read_light((*lights)[i]));
    }
    const JsonCursor objects = c.at("objects");
    const std::size_t n = objects.array_size();
    scene.objects.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
        scene.objects.push_back(read_object(objects[i], threads));
    return scene;
}

}  // namespace

Expected<ValidScene, SceneError> parse_valid_scene(std::string_view json_text, int threads) {
    auto document = detail::parse_json(json_text);
    if (!document) return Unexpected{document.error()};
    Scene scene;
    try {
        scene = read_scene(JsonCursor(*document), threads);
    } catch (const JsonError& e) {
        return Unexpected{e.error()};
    }
    return validated(std::move(scene));
}

Expected<Scene, SceneError> parse_scene(std::string_view json_text, int threads) {
    auto scene = parse_valid_scene(json_text, threads);
    if (!scene) return Unexpected{scene.error()};
    return std::move(scene).value().release();
}

}  // namespace tessera
