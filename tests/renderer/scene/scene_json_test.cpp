#include "tessera/scene_json.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

namespace tessera {
namespace {

Scene parse_ok(std::string_view text) {
    auto scene = parse_scene(text);
    EXPECT_TRUE(scene.has_value()) << (scene ? "" : scene.error().message) << "\nin: " << text;
    return scene ? std::move(scene).value() : Scene{};
}

SceneError parse_fails(std::string_view text) {
    auto scene = parse_scene(text);
    EXPECT_FALSE(scene.has_value()) << "accepted: " << text;
    return scene ? SceneError{} : scene.error();
}

// A scene whose only object is `object` (JSON text).
std::string with_object(const std::string& object) {
    return R"({"objects": [)" + object + "]}";
}

struct ErrorCase {
    std::string json;
    std::string path;
    std::string message;  // the whole message, place included
};

void expect_errors(const std::vector<ErrorCase>& cases) {
    for (const ErrorCase& c : cases) {
        SCOPED_TRACE(c.json);
        const SceneError e = parse_fails(c.json);
        EXPECT_EQ(e.code, ErrorCode::invalid_scene);
        EXPECT_EQ(e.path, c.path);
        EXPECT_EQ(e.message, c.message);
    }
}

std::string read_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

// The example of docs/scene-format.md.
constexpr const char* kSpecExample = R"json({
  "image":  {"width": 640, "height": 480},
  "camera": {"position": [0, 1, -6], "look_at": [0, 1, 0], "up": [0, 1, 0], "fov": 50},
  "render": {"max_depth": 5, "samples": 1, "sampler": "stratified", "seed": 0,
             "background": [0, 0, 0], "min_weight": 0.001, "transfer": "srgb"},
  "ambient": [0.05, 0.05, 0.05],
  "materials": {
    "mirror": {"color": [0.9, 0.9, 0.9], "diffuse": 0.1, "reflectivity": 0.8},
    "glass":  {"color": [1, 1, 1], "diffuse": 0, "specular": 0.5, "shininess": 200,
               "reflectivity": 0.1, "transparency": 0.9, "ior": 1.5},
    "floor":  {"color": [0.9, 0.9, 0.9], "pattern": {"type": "checker", "color": [0.1, 0.1, 0.1], "size": 1}}
  },
  "lights": [
    {"type": "point", "position": [-4, 6, -4], "color": [1, 1, 1], "intensity": 0.8},
    {"type": "rect", "corner": [2, 5, -2], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1],
     "intensity": 0.6, "samples": 16}
  ],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "floor"},
    {"type": "sphere", "center": [0, 1, 0], "radius": 1, "material": "glass"},
    {"type": "triangle", "vertices": [[-3, 0, 2], [-1, 0, 2], [-2, 2, 2]],
     "normals": [[0, 0, -1], [0, 0, -1], [0, 0, -1]], "material": "mirror"},
    {"type": "polygon", "vertices": [[2, 0, 3], [4, 0, 3], [4, 2, 3], [3, 1, 3], [2, 2, 3]]},
    {"type": "mesh", "positions": [[0,0,0], [1,0,0], [0,1,0]], "triangles": [[0, 1, 2]],
     "transform": {"scale": 2, "rotate": [0, 45, 0], "translate": [3, 0, 0]}},
    {"type": "mesh", "obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "material": {"color": [1, 0, 0]}}
  ]
})json";

TEST(SceneJson, EveryExampleSceneParses) {
    int count = 0;
    for (const auto& entry : std::filesystem::directory_iterator(TESSERA_SCENES_DIR)) {
        if (entry.path().extension() != ".json") continue;
        SCOPED_TRACE(entry.path().string());
        auto scene = parse_scene(read_file(entry.path()));
        EXPECT_TRUE(scene.has_value()) << (scene ? "" : scene.error().message);
        ++count;
    }
    EXPECT_GT(count, 0);
}

TEST(SceneJson, SpecExampleParses) {
    const Scene s = parse_ok(kSpecExample);
    EXPECT_EQ(s.camera.position, (Vec3{0, 1, -6}));
    EXPECT_EQ(s.camera.fov, 50);
    EXPECT_EQ(s.ambient, (Color{0.05, 0.05, 0.05}));
    ASSERT_EQ(s.materials.size(), 3u);
    EXPECT_EQ(s.materials.at("glass").ior, 1.5);
    ASSERT_TRUE(s.materials.at("floor").pattern.has_value());
    EXPECT_EQ(s.materials.at("floor").pattern->color, (Color{0.1, 0.1, 0.1}));
    ASSERT_EQ(s.lights.size(), 2u);
    const auto& rect = std::get<RectLight>(s.lights[1]);
    EXPECT_EQ(rect.edge_v, (Vec3{0, 0, 1}));
    EXPECT_EQ(rect.intensity, 0.6);
    ASSERT_EQ(s.objects.size(), 6u);
    EXPECT_EQ(std::get<std::string>(std::get<Plane>(s.objects[0]).material), "floor");
    const auto& triangle = std::get<Triangle>(s.objects[2]);
    ASSERT_TRUE(triangle.normals.has_value());
    EXPECT_EQ((*triangle.normals)[1], (Vec3{0, 0, -1}));
    EXPECT_EQ(std::get<Polygon>(s.objects[3]).vertices.size(), 5u);
    const auto& inline_mesh = std::get<Mesh>(s.objects[4]);
    EXPECT_FALSE(inline_mesh.from_obj);
    EXPECT_EQ(inline_mesh.transform.scale, (Vec3{2, 2, 2}));
    EXPECT_EQ(inline_mesh.transform.rotate, (Vec3{0, 45, 0}));
    EXPECT_EQ(inline_mesh.triangles[0], (Index3{0, 1, 2}));
    const auto& obj_mesh = std::get<Mesh>(s.objects[5]);
    EXPECT_TRUE(obj_mesh.from_obj);
    EXPECT_EQ(obj_mesh.positions.size(), 3u);
    EXPECT_EQ(std::get<Material>(obj_mesh.material).color, (Color{1, 0, 0}));
}

TEST(SceneJson, MinimalSceneHasTheSpecDefaults) {
    const Scene s = parse_ok(R"({"objects": []})");
    EXPECT_EQ(s.image.width, 640);
    EXPECT_EQ(s.image.height, 480);
    EXPECT_EQ(s.camera.position, (Vec3{0, 0, -5}));
    EXPECT_EQ(s.camera.look_at, (Vec3{0, 0, 0}));
    EXPECT_EQ(s.camera.up, (Vec3{0, 1, 0}));
    EXPECT_EQ(s.camera.fov, 60);
    EXPECT_EQ(s.render.max_depth, 5);
    EXPECT_EQ(s.render.samples, 1);
    EXPECT_EQ(s.render.sampler, SamplerKind::stratified);
    EXPECT_FALSE(s.render.adaptive.has_value());
    EXPECT_EQ(s.render.seed, 0u);
    EXPECT_EQ(s.render.background, (Color{0, 0, 0}));
    EXPECT_EQ(s.render.min_weight, 0.001);
    EXPECT_EQ(s.render.transfer, Transfer::srgb);
    EXPECT_EQ(s.ambient, (Color{0, 0, 0}));
    EXPECT_TRUE(s.materials.empty());
    EXPECT_TRUE(s.lights.empty());
    EXPECT_TRUE(s.objects.empty());
}

TEST(SceneJson, MaterialLightAndPatternDefaults) {
    const Scene s = parse_ok(R"({
        "materials": {"m": {"pattern": {"type": "checker"}}},
        "render": {"adaptive": {}},
        "lights": [{"type": "point", "position": [0, 5, 0]},
                   {"type": "rect", "corner": [0, 5, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1]}],
        "objects": [{"type": "plane"}]})");
    const Material& m = s.materials.at("m");
    EXPECT_EQ(m.color, (Color{1, 1, 1}));
    EXPECT_EQ(m.diffuse, 1);
    EXPECT_EQ(m.specular, 0);
    EXPECT_EQ(m.shininess, 32);
    EXPECT_EQ(m.reflectivity, 0);
    EXPECT_EQ(m.transparency, 0);
    EXPECT_EQ(m.ior, 1);
    ASSERT_TRUE(m.pattern.has_value());
    EXPECT_EQ(m.pattern->color, (Color{0, 0, 0}));
    EXPECT_EQ(m.pattern->size, 1);
    ASSERT_TRUE(s.render.adaptive.has_value());
    EXPECT_EQ(s.render.adaptive->threshold, 0.01);
    EXPECT_EQ(s.render.adaptive->max_samples, 64);
    const auto& point = std::get<PointLight>(s.lights[0]);
    EXPECT_EQ(point.color, (Color{1, 1, 1}));
    EXPECT_EQ(point.intensity, 1);
    const auto& rect = std::get<RectLight>(s.lights[1]);
    EXPECT_EQ(rect.color, (Color{1, 1, 1}));
    EXPECT_EQ(rect.intensity, 1);
    EXPECT_EQ(rect.samples, 16);
    EXPECT_FALSE(rect.adaptive.has_value());
    const auto& plane = std::get<Plane>(s.objects[0]);
    EXPECT_EQ(plane.point, (Vec3{0, 0, 0}));
    EXPECT_EQ(plane.normal, (Vec3{0, 1, 0}));
    EXPECT_TRUE(std::holds_alternative<std::monostate>(plane.material));
}

TEST(SceneJson, ReadsAdaptiveAreaLights) {
    const Scene s = parse_ok(R"({"lights": [{"type": "rect", "corner": [0, 5, 0],
        "edge_u": [1, 0, 0], "edge_v": [0, 0, 1], "samples": 64, "adaptive": 2}],
        "objects": []})");
    const auto& rect = std::get<RectLight>(s.lights[0]);
    ASSERT_TRUE(rect.adaptive.has_value());
    EXPECT_EQ(*rect.adaptive, 2);
}

TEST(SceneJson, ReadsEnumerations) {
    const Scene s =
        parse_ok(R"({"render": {"sampler": "sobol", "transfer": "linear"}, "objects": []})");
    EXPECT_EQ(s.render.sampler, SamplerKind::sobol);
    EXPECT_EQ(s.render.transfer, Transfer::linear);
    EXPECT_EQ(parse_ok(R"({"render": {"sampler": "random"}, "objects": []})").render.sampler,
              SamplerKind::random);
}

TEST(SceneJson, MalformedJsonGivesLineAndColumn) {
    // The comma missing at the end of line 2 is noticed at the key on line 3.
    const SceneError e = parse_fails("{\n  \"image\": {\"width\": 10}\n  \"objects\": []\n}");
    EXPECT_EQ(e.code, ErrorCode::malformed_json);
    EXPECT_EQ(e.line, 3);
    EXPECT_EQ(e.column, 11);
    EXPECT_EQ(e.path, "");
    EXPECT_EQ(e.message,
              "line 3, column 11: syntax error while parsing object - unexpected string literal; "
              "expected '}'");
}

TEST(SceneJson, MalformedJsonCases) {
    using namespace std::string_literals;  // "..."s keeps the NUL bytes
    struct Case {
        std::string text;
        int line, column;
        std::string message;
    };
    const std::vector<Case> cases = {
        {"", 1, 1,
         "line 1, column 1: syntax error while parsing value - unexpected end of input; expected "
         "'[', '{', or a literal"},
        {"  \n\t ", 2, 3,
         "line 2, column 3: syntax error while parsing value - unexpected end of input; expected "
         "'[', '{', or a literal"},
        {"{\"objects\": [", 1, 14,
         "line 1, column 14: syntax error while parsing value - unexpected end of input; "
         "expected '[', '{', or a literal"},
        {"{\"objects\": []} x", 1, 17,
         "line 1, column 17: syntax error while parsing value - invalid literal; last read: "
         "'\"objects\": []} x'; expected end of input"},
        {"{\"objects\": [],\n}", 2, 1,
         "line 2, column 1: syntax error while parsing object key - unexpected '}'; expected "
         "string literal"},
        {"{\"objects\": [1 2]}", 1, 16,
         "line 1, column 16: syntax error while parsing array - unexpected number literal; "
         "expected ']'"},
        // A NUL byte anywhere (nlohmann's lexer would end the input there); an error before it
        // is still the one named.
        {"{\"objects\": []}\0garbage"s, 1, 16,
         "line 1, column 16: a NUL byte, which JSON does not allow"},
        {"{\"objects\": [\"a\0\"]}"s, 1, 16,
         "line 1, column 16: a NUL byte, which JSON does not allow"},
        {"{\"objects\": [1 2]}\0"s, 1, 16,
         "line 1, column 16: syntax error while parsing array - unexpected number literal; "
         "expected ']'"},
        {"{\"objects\": [], \"a\": \"\xff\"}", 1, 23,
         "line 1, column 23: syntax error while parsing value - invalid string: ill-formed UTF-8 "
         "byte; last read: '\"\xff'"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.text);
        const SceneError e = parse_fails(c.text);
        EXPECT_EQ(e.code, ErrorCode::malformed_json);
        EXPECT_EQ(e.line, c.line);
        EXPECT_EQ(e.column, c.column);
        EXPECT_EQ(e.message, c.message);
    }
}

TEST(SceneJson, RefusesNestingDeeperThan64Levels) {
    // The document is level 1 and "objects" level 2, so 62 more arrays reach 64 levels.
    auto nested = [](int arrays) {
        return R"({"objects": )" + std::string(arrays, '[') + std::string(arrays, ']') + "}";
    };
    EXPECT_EQ(parse_fails(nested(63)).code, ErrorCode::invalid_scene);  // 64 levels: JSON
    const SceneError e = parse_fails(nested(64));
    EXPECT_EQ(e.code, ErrorCode::malformed_json);
    std::string path = "/objects";
    for (int i = 0; i < 63; ++i)
        path += "/0";
    EXPECT_EQ(e.path, path);
    EXPECT_EQ(e.line, 1);
    EXPECT_EQ(e.column, 76);  // the 65th bracket: 12 characters, then 63 more brackets
    EXPECT_EQ(e.message, "line 1, column 76: nesting deeper than 64 levels");
}

TEST(SceneJson, RefusesDuplicateKeys) {
    expect_errors({
        {R"({"objects": [], "objects": []})", "/objects", "/objects: duplicate key"},
        {with_object(R"({"type": "sphere", "center": [0, 0, 0], "radius": 1, "radius": 2})"),
         "/objects/0/radius", "/objects/0/radius: duplicate key"},
        {R"({"materials": {"a/b": {}, "a/b": {}}, "objects": []})", "/materials/a~1b",
         "/materials/a~1b: duplicate key"},
    });
}

TEST(SceneJson, RefusesNumbersBeyondADouble) {
    const std::string huge_integer = "1" + std::string(400, '0');
    expect_errors({
        {with_object(R"({"type": "sphere", "center": [0, 1e400, 0], "radius": 1})"),
         "/objects/0/center/1", "/objects/0/center/1: must be a finite number"},
        {with_object(R"({"type": "sphere", "center": [0, 0, 0], "radius": -1e400})"),
         "/objects/0/radius", "/objects/0/radius: must be a finite number"},
        {R"({"image": {"width": )" + huge_integer + R"(}, "objects": []})", "/image/width",
         "/image/width: must be a finite number"},
        {"1e400", "", "the scene must be a finite number"},
    });
}

TEST(SceneJson, RefusesUnknownKeys) {
    expect_errors({
        {R"({"objects": [], "lihgts": []})", "/lihgts",
         "/lihgts: unknown key (did you mean \"lights\"?)"},
        {R"({"camera": {"foov": 40}, "objects": []})", "/camera/foov",
         "/camera/foov: unknown key (did you mean \"fov\"?)"},
        {R"({"render": {"adaptive": {"limit": 2}}, "objects": []})", "/render/adaptive/limit",
         "/render/adaptive/limit: unknown key"},
        {R"({"materials": {"m": {"pattern": {"type": "checker", "colour": [0, 0, 0]}}},
            "objects": []})",
         "/materials/m/pattern/colour",
         "/materials/m/pattern/colour: unknown key (did you mean "
         "\"color\"?)"},
        {R"({"objects": [{"type": "plane"}, {"type": "plane"},
                         {"type": "sphere", "center": [0, 0, 0], "radiuss": 1}]})",
         "/objects/2/radiuss", "/objects/2/radiuss: unknown key (did you mean \"radius\"?)"},
        // A key of another kind of object is still unknown here.
        {with_object(
             R"({"type": "sphere", "center": [0, 0, 0], "radius": 1, "normal": [0, 1, 0]})"),
         "/objects/0/normal", "/objects/0/normal: unknown key"},
        // Without a type, a misspelt "type" is the better report.
        {with_object(R"({"typ": "sphere", "center": [0, 0, 0], "radius": 1})"), "/objects/0/typ",
         "/objects/0/typ: unknown key (did you mean \"type\"?)"},
        {R"({"lights": [{"type": "point", "position": [0, 1, 0], "colour": [1, 1, 1]}],
            "objects": []})",
         "/lights/0/colour", "/lights/0/colour: unknown key (did you mean \"color\"?)"},
        {with_object(R"({"type": "mesh", "obj": "", "transform": {"scael": 2}})"),
         "/objects/0/transform/scael",
         "/objects/0/transform/scael: unknown key (did you mean "
         "\"scale\"?)"},
    });
}

TEST(SceneJson, RefusesWrongTypes) {
    expect_errors({
        {"[]", "", "the scene must be an object"},
        {R"({"objects": {}})", "/objects", "/objects: must be an array"},
        {R"({"camera": "front", "objects": []})", "/camera", "/camera: must be an object"},
        {R"({"image": {"width": "640"}, "objects": []})", "/image/width",
         "/image/width: must be an integer"},
        {R"({"image": {"width": 640.5}, "objects": []})", "/image/width",
         "/image/width: must be an integer"},
        {R"({"image": {"height": 3e9}, "objects": []})", "/image/height",
         "/image/height: must be an integer from -2147483648 to 2147483647"},
        {R"({"render": {"samples": true}, "objects": []})", "/render/samples",
         "/render/samples: must be an integer"},
        {R"({"camera": {"fov": null}, "objects": []})", "/camera/fov",
         "/camera/fov: must be a number"},
        {R"({"camera": {"position": [0, 0]}, "objects": []})", "/camera/position",
         "/camera/position: must be an array of 3 numbers"},
        {R"({"camera": {"position": [0, "1", 0]}, "objects": []})", "/camera/position/1",
         "/camera/position/1: must be a number"},
        {R"({"ambient": 0.1, "objects": []})", "/ambient",
         "/ambient: must be an array of 3 numbers"},
        {R"({"render": {"sampler": 3}, "objects": []})", "/render/sampler",
         "/render/sampler: must be a string"},
        {R"({"render": {"seed": -1}, "objects": []})", "/render/seed",
         "/render/seed: must be a non-negative integer"},
        {R"({"render": {"seed": 0.5}, "objects": []})", "/render/seed",
         "/render/seed: must be a non-negative integer"},
        {R"({"render": {"seed": 1.8446744073709552e19}, "objects": []})", "/render/seed",
         "/render/seed: must be at most 18446744073709551615"},
        {R"({"materials": [], "objects": []})", "/materials", "/materials: must be an object"},
        {R"({"materials": {"m": 1}, "objects": []})", "/materials/m",
         "/materials/m: must be an object"},
        {R"({"lights": [5], "objects": []})", "/lights/0", "/lights/0: must be an object"},
        {R"({"objects": [7]})", "/objects/0", "/objects/0: must be an object"},
        {with_object(R"({"type": 1})"), "/objects/0/type", "/objects/0/type: must be a string"},
        {with_object(R"({"type": "plane", "material": 5})"), "/objects/0/material",
         "/objects/0/material: must be a material name or an object"},
        {with_object(R"({"type": "polygon", "vertices": [[0, 0, 0], [1, 0]]})"),
         "/objects/0/vertices/1", "/objects/0/vertices/1: must be an array of 3 numbers"},
        {with_object(R"({"type": "polygon", "vertices": [[0, 0, 0], [1, 0, false]]})"),
         "/objects/0/vertices/1/2", "/objects/0/vertices/1/2: must be a number"},
        {with_object(R"({"type": "triangle", "vertices": [[0, 0, 0], [1, 0, 0]]})"),
         "/objects/0/vertices", "/objects/0/vertices: must be an array of 3 vertices"},
        {with_object(R"({"type": "triangle", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                         "normals": [[0, 0, 1]]})"),
         "/objects/0/normals", "/objects/0/normals: must be an array of 3 normals"},
        {with_object(R"({"type": "mesh", "positions": [], "triangles": [[0, 1]]})"),
         "/objects/0/triangles/0", "/objects/0/triangles/0: must be an array of 3 indices"},
        {with_object(R"({"type": "mesh", "positions": [], "triangles": [[0, 1, 2], [0, -1, 2]]})"),
         "/objects/0/triangles/1/1", "/objects/0/triangles/1/1: must be a non-negative integer"},
        {with_object(R"({"type": "mesh", "positions": [], "triangles": [[0, 1.5, 2]]})"),
         "/objects/0/triangles/0/1", "/objects/0/triangles/0/1: must be a non-negative integer"},
        {with_object(R"({"type": "mesh", "positions": [], "triangles": [[0, 1, 4294967296]]})"),
         "/objects/0/triangles/0/2", "/objects/0/triangles/0/2: must be less than 4294967296"},
        {with_object(R"({"type": "mesh", "obj": 3})"), "/objects/0/obj",
         "/objects/0/obj: must be a string"},
        {with_object(R"({"type": "mesh", "obj": "", "transform": {"scale": "2"}})"),
         "/objects/0/transform/scale",
         "/objects/0/transform/scale: must be a number or an array of 3 numbers"},
        {with_object(R"({"type": "mesh", "obj": "", "transform": {"scale": [1, 2]}})"),
         "/objects/0/transform/scale",
         "/objects/0/transform/scale: must be a number or an array of 3 numbers"},
    });
}

TEST(SceneJson, AcceptsIntegerValuedFloatsWhereIntegersGo) {
    const Scene s = parse_ok(R"({"image": {"width": 640.0, "height": 4.8e2},
        "render": {"samples": 4.0, "seed": 1e3, "adaptive": {"max_samples": 16.0}},
        "objects": [{"type": "mesh", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                     "triangles": [[0.0, 1, 2e0]]}]})");
    EXPECT_EQ(s.image.width, 640);
    EXPECT_EQ(s.image.height, 480);
    EXPECT_EQ(s.render.samples, 4);
    EXPECT_EQ(s.render.seed, 1000u);
    EXPECT_EQ(s.render.adaptive->max_samples, 16);
    EXPECT_EQ(std::get<Mesh>(s.objects[0]).triangles[0], (Index3{0, 1, 2}));
}

TEST(SceneJson, SeedTakesTheWholeUnsignedRange) {
    const Scene s = parse_ok(R"({"render": {"seed": 18446744073709551615}, "objects": []})");
    EXPECT_EQ(s.render.seed, 18446744073709551615u);
}

TEST(SceneJson, RefusesMissingRequiredKeys) {
    const std::string light = R"("type": "rect", "corner": [0, 5, 0], "edge_u": [1, 0, 0])";
    expect_errors({
        {"{}", "/objects", "/objects: is required"},
        {with_object("{}"), "/objects/0/type", "/objects/0/type: is required"},
        {with_object(R"({"type": "sphere", "radius": 1})"), "/objects/0/center",
         "/objects/0/center: is required"},
        {with_object(R"({"type": "sphere", "center": [0, 0, 0]})"), "/objects/0/radius",
         "/objects/0/radius: is required"},
        {with_object(R"({"type": "polygon"})"), "/objects/0/vertices",
         "/objects/0/vertices: is required"},
        {with_object(R"({"type": "triangle"})"), "/objects/0/vertices",
         "/objects/0/vertices: is required"},
        {with_object(R"({"type": "mesh", "positions": []})"), "/objects/0/triangles",
         "/objects/0/triangles: is required"},
        {with_object(R"({"type": "mesh", "triangles": []})"), "/objects/0/positions",
         "/objects/0/positions: is required"},
        {with_object(R"({"type": "mesh"})"), "/objects/0",
         "/objects/0: must have one of: positions and triangles, obj, or file"},
        {with_object(R"({"type": "mesh", "obj": "", "positions": []})"), "/objects/0",
         "/objects/0: must have one of: positions and triangles, obj, or file"},
        {with_object(R"({"type": "mesh", "obj": "", "normals": []})"), "/objects/0/normals",
         "/objects/0/normals: goes with positions and triangles; in obj, normals are vn "
         "statements"},
        {R"({"lights": [{"position": [0, 1, 0]}], "objects": []})", "/lights/0/type",
         "/lights/0/type: is required"},
        {R"({"lights": [{"type": "point"}], "objects": []})", "/lights/0/position",
         "/lights/0/position: is required"},
        {R"({"lights": [{)" + light + R"(}], "objects": []})", "/lights/0/edge_v",
         "/lights/0/edge_v: is required"},
        {R"({"lights": [{"type": "rect"}], "objects": []})", "/lights/0/corner",
         "/lights/0/corner: is required"},
        {R"({"materials": {"m": {"pattern": {"size": 2}}}, "objects": []})",
         "/materials/m/pattern/type", "/materials/m/pattern/type: is required"},
    });
}

TEST(SceneJson, RefusesUnknownTypeNames) {
    expect_errors({
        {R"({"objects": [{"type": "plane"}, {"type": "plane"}, {"type": "cube"}]})",
         "/objects/2/type",
         "/objects/2/type: unknown object type \"cube\" (expected sphere, plane, polygon, "
         "triangle or mesh)"},
        {R"({"lights": [{"type": "spot"}], "objects": []})", "/lights/0/type",
         "/lights/0/type: unknown light type \"spot\" (expected point or rect)"},
        {R"({"render": {"sampler": "halton"}, "objects": []})", "/render/sampler",
         "/render/sampler: unknown sampler \"halton\" (expected random, stratified or sobol)"},
        {R"({"render": {"transfer": "gamma"}, "objects": []})", "/render/transfer",
         "/render/transfer: unknown transfer \"gamma\" (expected srgb or linear)"},
        {R"({"materials": {"m": {"pattern": {"type": "stripes"}}}, "objects": []})",
         "/materials/m/pattern/type",
         "/materials/m/pattern/type: unknown pattern type \"stripes\" (expected checker)"},
        // The value is quoted as JSON, so that a quote in it cannot garble the message.
        {with_object(R"({"type": "a\"b"})"), "/objects/0/type",
         "/objects/0/type: unknown object type \"a\\\"b\" (expected sphere, plane, polygon, "
         "triangle or mesh)"},
    });
}

TEST(SceneJson, ResolvesMaterialReferences) {
    const Scene s = parse_ok(R"({"materials": {"glass": {"ior": 1.5}}, "objects": [
        {"type": "plane", "material": "glass"},
        {"type": "plane", "material": {"diffuse": 0.5}},
        {"type": "plane"}]})");
    EXPECT_EQ(std::get<std::string>(std::get<Plane>(s.objects[0]).material), "glass");
    EXPECT_EQ(std::get<Material>(std::get<Plane>(s.objects[1]).material).diffuse, 0.5);
    EXPECT_TRUE(std::holds_alternative<std::monostate>(std::get<Plane>(s.objects[2]).material));

    expect_errors({{R"({"materials": {"glass": {}}, "objects": [
        {"type": "plane", "material": "glass"}, {"type": "plane", "material": "glas"}]})",
                    "/objects/1/material", "/objects/1/material: unknown material \"glas\""}});
}

TEST(SceneJson, EscapesKeysInPointers) {
    expect_errors({
        {R"({"materials": {"a/b~c": {"ior": 0}}, "objects": []})", "/materials/a~1b~0c/ior",
         "/materials/a~1b~0c/ior: must be greater than 0"},
        {R"({"materials": {"~": {"x/y": 1}}, "objects": []})", "/materials/~0/x~1y",
         "/materials/~0/x~1y: unknown key"},
        {R"({"materials": {"": {"ior": -1}}, "objects": []})", "/materials//ior",
         "/materials//ior: must be greater than 0"},
    });
}

TEST(SceneJson, ReadsInlineMeshes) {
    const Scene s = parse_ok(with_object(R"({"type": "mesh",
        "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]],
        "triangles": [[0, 1, 2], [1, 3, 2]],
        "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, 1]],
        "transform": {"scale": [1, 2, 3], "translate": [0, 0, 5]}})"));
    const auto& mesh = std::get<Mesh>(s.objects[0]);
    EXPECT_FALSE(mesh.from_obj);
    EXPECT_EQ(mesh.positions.size(), 4u);
    EXPECT_EQ(mesh.triangles[1], (Index3{1, 3, 2}));
    EXPECT_EQ(mesh.normals.size(), 4u);
    EXPECT_TRUE(mesh.normal_indices.empty());
    EXPECT_EQ(mesh.transform.scale, (Vec3{1, 2, 3}));
    EXPECT_EQ(mesh.transform.rotate, (Vec3{0, 0, 0}));
    EXPECT_EQ(mesh.transform.translate, (Vec3{0, 0, 5}));
}

TEST(SceneJson, ReadsObjMeshes) {
    const Scene s = parse_ok(with_object(
        R"({"type": "mesh", "obj": "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"})"));
    const auto& mesh = std::get<Mesh>(s.objects[0]);
    EXPECT_TRUE(mesh.from_obj);
    EXPECT_EQ(mesh.triangles.size(), 2u);
}

TEST(SceneJson, ObjErrorsNameTheirLine) {
    const SceneError e = parse_fails(
        R"({"objects": [{"type": "plane"}, {"type": "mesh", "obj": "v 0 0 0\nv 1 0 0\n\nf 1 2 9\n"}]})");
    EXPECT_EQ(e.code, ErrorCode::invalid_scene);
    EXPECT_EQ(e.path, "/objects/1/obj");
    EXPECT_EQ(e.line, 4);
    EXPECT_EQ(e.message, "/objects/1/obj: line 4: face index 9 is out of range (2 vertices)");
}

TEST(SceneJson, ValidatesWhatItParses) {
    expect_errors({
        {with_object(R"({"type": "sphere", "center": [0, 0, 0], "radius": 0})"),
         "/objects/0/radius", "/objects/0/radius: must be greater than 0"},
        {R"({"camera": {"position": [0, 0, 0], "look_at": [0, 0, 0]}, "objects": []})",
         "/camera/look_at", "/camera/look_at: must differ from position"},
    });
}

TEST(SceneJson, TriangleCountOfTheSpecExample) {
    // One triangle, a pentagon (3), an inline mesh (1) and an OBJ mesh (1).
    EXPECT_EQ(triangle_count(parse_ok(kSpecExample)), 6u);
    EXPECT_EQ(triangle_count(Scene{}), 0u);
}

TEST(SceneJson, ErrorCodeNames) {
    EXPECT_STREQ(code_name(ErrorCode::malformed_json), "malformed_json");
    EXPECT_STREQ(code_name(ErrorCode::invalid_scene), "invalid_scene");
}

}  // namespace
}  // namespace tessera
