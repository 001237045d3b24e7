#include "tessera/scene_json.h"

#include <array>
#include <string>
#include <string_view>

#include "scene/json_reader.h"
#include "scene/mesh_file.h"
#include "scene/obj_reader.h"
#include "scene/relative_path.h"
#include "scene/texture_reader.h"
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
constexpr std::array<std::string_view, 8> kMeshKeys{"type", "positions", "triangles", "normals",
                                                    "obj",  "file",      "transform", "material"};
constexpr std::array<std::string_view, 13> kAnyObjectKeys{
    "type",    "material",  "center",    "radius", "point", "normal",   "vertices",
    "normals", "positions", "triangles", "obj",    "file",  "transform"};

// What reading needs beside the JSON: the threads for OBJ text, the files a scene names by
// path, and the scene's textures and warnings, which those files add to.
struct ReadContext {
    int threads = 0;
    const SceneFiles& files;
    Scene& scene;
};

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

// A material's "texture": a scene path, its image decoded once for every material naming it.
std::string read_texture_path(const JsonCursor& c, ReadContext& context) {
    const std::string path = c.string();
    if (auto why = detail::refused_scene_path(path)) c.fail(*why);
    const std::string key = detail::scene_path(path);
    if (context.scene.textures.count(key)) return key;
    const auto bytes = context.files ? context.files(key) : std::nullopt;
    if (!bytes) c.fail(key + ": no such file among the scene's files");
    auto texture = detail::read_texture(*bytes);
    if (!texture) c.fail(key + ": " + texture.error());
    context.scene.textures.emplace(key, std::move(texture).value());
    return key;
}

Material read_material(const JsonCursor& c, ReadContext& context) {
    c.expect_keys({"color", "diffuse", "specular", "shininess", "reflectivity", "transparency",
                   "ior", "pattern", "texture"});
    Material m;
    c.optional("color", m.color);
    c.optional("diffuse", m.diffuse);
    c.optional("specular", m.specular);
    c.optional("shininess", m.shininess);
    c.optional("reflectivity", m.reflectivity);
    c.optional("transparency", m.transparency);
    c.optional("ior", m.ior);
    if (auto p = c.find("pattern")) m.pattern = read_pattern(*p);
    if (auto t = c.find("texture")) m.texture = read_texture_path(*t, context);
    return m;
}

// Names are resolved by validate(), which sees the whole scene.
MaterialRef read_material_ref(const JsonCursor& object, ReadContext& context) {
    const auto c = object.find("material");
    if (!c) return std::monostate{};
    if (c->json().is_string()) return c->string();
    if (c->json().is_object()) return read_material(*c, context);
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

// Reading a mesh's files: warnings go to the scene, named by the mesh's pointer.
struct MeshFiles {
    std::vector<std::string> warnings;
    detail::MeshFileContext context;
    explicit MeshFiles(ReadContext& c) : context{c.files, c.threads, c.scene.textures, warnings} {}
    void report(const JsonCursor& c, Scene& scene) {
        for (std::string& w : warnings)
            scene.warnings.push_back({c.pointer(), std::move(w)});
    }
};

[[noreturn]] void fail_mesh_file(const JsonCursor& c, const detail::MeshFileError& error) {
    SceneError e = c.error(error.message);
    e.line = error.line;
    throw JsonError(std::move(e));
}

Mesh read_mesh(const JsonCursor& c, ReadContext& context) {
    c.expect_keys(kMeshKeys);
    const int sources = c.has("obj") + c.has("file") + (c.has("positions") || c.has("triangles"));
    if (sources != 1) {
        c.fail("must have one of: positions and triangles, obj, or file");
    }
    Mesh mesh;
    if (c.has("obj") || c.has("file")) {
        if (auto n = c.find("normals")) {
            n->fail("goes with positions and triangles; in obj, normals are vn statements");
        }
    }
    MeshFiles files(context);
    if (auto file = c.find("file")) {
        const std::string path = file->string();
        if (auto why = detail::refused_scene_path(path)) file->fail(*why);
        auto read = detail::read_mesh_file(detail::scene_path(path), files.context);
        if (!read) fail_mesh_file(*file, read.error());
        mesh = std::move(read).value();
    } else if (c.has("obj")) {
        const JsonCursor obj = c.at("obj");
        std::vector<detail::ObjWarning> obj_warnings;
        auto read = detail::read_obj(obj.string(), context.threads, detail::kObjParallelBytes,
                                     &obj_warnings);
        if (!read) {
            SceneError e = obj.error("line " + std::to_string(read.error().line) + ": " +
                                     read.error().message);
            e.line = read.error().line;
            throw JsonError(std::move(e));
        }
        mesh = std::move(read).value();
        for (const detail::ObjWarning& w : obj_warnings)
            files.warnings.push_back(detail::obj_warning_text(w));
        // Inline OBJ text lies in the scene's folder: its mtllib is relative to that.
        if (auto attached = detail::attach_materials(mesh, "", files.context); !attached) {
            fail_mesh_file(obj, attached.error());
        }
    } else {
        mesh.positions = c.at("positions").vec3_array();
        mesh.triangles = c.at("triangles").index3_array();
        if (auto n = c.find("normals")) mesh.normals = n->vec3_array();
    }
    if (auto t = c.find("transform")) mesh.transform = read_transform(*t);
    mesh.material = read_material_ref(c, context);
    files.report(c, context.scene);
    return mesh;
}

Object read_object(const JsonCursor& c, ReadContext& context) {
    switch (read_kind(c, kObjectNames, "object type", kAnyObjectKeys)) {
        case kSphere: {
            c.expect_keys(kSphereKeys);
            Sphere sphere;
            sphere.center = c.at("center").vec3();
            sphere.radius = c.at("radius").number();
            sphere.material = read_material_ref(c, context);
            return sphere;
        }
        case kPlane: {
            c.expect_keys(kPlaneKeys);
            Plane plane;
            c.optional("point", plane.point);
            c.optional("normal", plane.normal);
            plane.material = read_material_ref(c, context);
            return plane;
        }
        case kPolygon: {
            c.expect_keys(kPolygonKeys);
            Polygon polygon;
            polygon.vertices = c.at("vertices").vec3_array();
            polygon.material = read_material_ref(c, context);
            return polygon;
        }
        case kTriangle: {
            c.expect_keys(kTriangleKeys);
            Triangle triangle;
            triangle.vertices = read_three(c.at("vertices"), "vertices");
            if (auto n = c.find("normals")) triangle.normals = read_three(*n, "normals");
            triangle.material = read_material_ref(c, context);
            return triangle;
        }
        default:
            return read_mesh(c, context);
    }
}

// A textured material on a surface without texture coordinates shows its colour alone:
// said once per object.
void warn_untextured(Scene& scene) {
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        std::visit(
            [&](const auto& o) {
                const Material* m = std::get_if<Material>(&o.material);
                if (const auto* name = std::get_if<std::string>(&o.material)) {
                    const auto it = scene.materials.find(*name);
                    if (it != scene.materials.end()) m = &it->second;
                }
                bool textured = m && !m->texture.empty();
                bool has_uvs = false;
                if constexpr (std::is_same_v<std::decay_t<decltype(o)>, Mesh>) {
                    has_uvs = !o.uvs.empty();
                    if (std::holds_alternative<std::monostate>(o.material)) {
                        for (const Material& mm : o.materials)
                            textured = textured || !mm.texture.empty();
                    }
                }
                if (textured && !has_uvs) {
                    scene.warnings.push_back(
                        {detail::pointer_append("/objects", i),
                         "textured material on a surface without texture coordinates (vt); "
                         "its colour alone"});
                }
            },
            scene.objects[i]);
    }
}

Scene read_scene(const JsonCursor& c, int threads, const SceneFiles& files) {
    c.expect_keys({"image", "camera", "render", "ambient", "materials", "lights", "objects"});
    Scene scene;
    ReadContext context{threads, files, scene};
    if (auto image = c.find("image")) scene.image = read_image(*image);
    if (auto camera = c.find("camera")) scene.camera = read_camera(*camera);
    if (auto render = c.find("render")) scene.render = read_render(*render);
    c.optional("ambient", scene.ambient);
    if (auto materials = c.find("materials")) {
        for (const auto& [name, value] : materials->object()) {
            const JsonCursor m(value, detail::pointer_append(materials->pointer(), name));
            scene.materials.emplace(name, read_material(m, context));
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
        scene.objects.push_back(read_object(objects[i], context));
    warn_untextured(scene);
    return scene;
}

}  // namespace

Expected<ValidScene, SceneError> parse_valid_scene(std::string_view json_text, int threads,
                                                   const SceneFiles& files) {
    auto document = detail::parse_json(json_text);
    if (!document) return Unexpected{document.error()};
    Scene scene;
    try {
        scene = read_scene(JsonCursor(*document), threads, files);
    } catch (const JsonError& e) {
        return Unexpected{e.error()};
    }
    return validated(std::move(scene));
}

Expected<Scene, SceneError> parse_scene(std::string_view json_text, int threads,
                                        const SceneFiles& files) {
    auto scene = parse_valid_scene(json_text, threads, files);
    if (!scene) return Unexpected{scene.error()};
    return std::move(scene).value().release();
}

}  // namespace tessera
