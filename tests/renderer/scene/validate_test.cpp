#include "tessera/validate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace tessera {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A valid scene with something of every kind, at known indices: lights 0 (point) and 1 (rect);
// objects 0 sphere, 1 plane, 2 polygon, 3 triangle, 4 mesh.
Scene full_scene() {
    Scene s;
    s.render.samples = 4;
    Material m;
    m.pattern = CheckerPattern{};
    s.materials["m"] = m;
    s.lights.push_back(PointLight{{0, 5, 0}});
    s.lights.push_back(RectLight{{0, 5, 0}, {1, 0, 0}, {0, 0, 1}});
    s.objects.push_back(Sphere{{0, 1, 0}, 1, std::string("m")});
    s.objects.push_back(Plane{});
    s.objects.push_back(Polygon{{{0, 0, 3}, {2, 0, 3}, {2, 2, 3}, {0, 2, 3}}, {}});
    s.objects.push_back(Triangle{{Vec3{0, 0, 2}, Vec3{1, 0, 2}, Vec3{0, 1, 2}}, {}, {}});
    Mesh mesh;
    mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    mesh.triangles = {{0, 1, 2}, {2, 1, 0}};
    s.objects.push_back(mesh);
    return s;
}

template <class T>
T& object(Scene& s, std::size_t i) {
    return std::get<T>(s.objects[i]);
}

struct Case {
    const char* name;
    std::function<void(Scene&)> change;
    std::string path;
    std::string sentence;  // the message is "<path>: <sentence>"
};

void expect_refused(const std::vector<Case>& cases) {
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        Scene s = full_scene();
        c.change(s);
        const auto e = validate(s);
        ASSERT_TRUE(e.has_value());
        EXPECT_EQ(e->code, ErrorCode::invalid_scene);
        EXPECT_EQ(e->path, c.path);
        EXPECT_EQ(e->message, c.path + ": " + c.sentence);
    }
}

void expect_accepted(const std::vector<Case>& cases) {
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        Scene s = full_scene();
        c.change(s);
        const auto e = validate(s);
        EXPECT_FALSE(e.has_value()) << e->message;
    }
}

TEST(Validate, AcceptsValidScenes) {
    EXPECT_FALSE(validate(Scene{}).has_value());
    const auto e = validate(full_scene());
    EXPECT_FALSE(e.has_value()) << e->message;
}

TEST(Validate, ImageSize) {
    expect_refused({
        {"zero width", [](Scene& s) { s.image.width = 0; }, "/image/width",
         "must be greater than 0"},
        {"negative height", [](Scene& s) { s.image.height = -1; }, "/image/height",
         "must be greater than 0"},
    });
}

TEST(Validate, CameraFieldOfView) {
    const std::string sentence = "must be greater than 0 and less than 180";
    expect_refused({
        {"zero", [](Scene& s) { s.camera.fov = 0; }, "/camera/fov", sentence},
        {"180", [](Scene& s) { s.camera.fov = 180; }, "/camera/fov", sentence},
        {"negative", [](Scene& s) { s.camera.fov = -10; }, "/camera/fov", sentence},
        {"NaN", [](Scene& s) { s.camera.fov = kNaN; }, "/camera/fov", sentence},
    });
    expect_accepted({{"179.9", [](Scene& s) { s.camera.fov = 179.9; }, "", ""}});
}

TEST(Validate, CameraLookAtDiffersFromPosition) {
    expect_refused({
        {"same point", [](Scene& s) { s.camera.look_at = s.camera.position; }, "/camera/look_at",
         "must differ from position"},
        {"overflowing distance",
         [](Scene& s) {
             s.camera.position = {-1e308, 0, 0};
             s.camera.look_at = {1e308, 0, 0};
         },
         "/camera/look_at", "must be a finite distance from position"},
    });
}

TEST(Validate, CameraUp) {
    expect_refused({
        {"zero",
         [](Scene& s) {
             s.camera.up = {0, 0, 0};
         },
         "/camera/up", "must not be zero"},
        {"along the view",
         [](Scene& s) {
             s.camera.up = {0, 0, 3};
         },
         "/camera/up", "must not be parallel to the view direction"},
        {"against the view",
         [](Scene& s) {
             s.camera.up = {0, 0, -1};
         },
         "/camera/up", "must not be parallel to the view direction"},
        {"within 1e-9 of the view",
         [](Scene& s) {
             s.camera.up = {1e-10, 0, 1};
         },
         "/camera/up", "must not be parallel to the view direction"},
        {"infinite",
         [](Scene& s) {
             s.camera.up = {0, kInf, 0};
         },
         "/camera/up/1", "must be a finite number"},
    });
    expect_accepted({
        {"slightly off the view",
         [](Scene& s) {
             s.camera.up = {1e-6, 0, 1};
         },
         "", ""},
        // Scaled before normalising, so neither underflows to zero length.
        {"subnormal",
         [](Scene& s) {
             s.camera.up = {0, 1e-310, 0};
         },
         "", ""},
        {"huge",
         [](Scene& s) {
             s.camera.up = {0, 1e308, 1e308};
         },
         "", ""},
    });
}

TEST(Validate, CameraPointsAreFinite) {
    expect_refused({{"NaN position", [](Scene& s) { s.camera.position.z = kNaN; },
                     "/camera/position/2", "must be a finite number"}});
}

TEST(Validate, RenderSettings) {
    expect_refused({
        {"max_depth", [](Scene& s) { s.render.max_depth = -1; }, "/render/max_depth",
         "must not be negative"},
        {"max_depth 1001", [](Scene& s) { s.render.max_depth = 1001; }, "/render/max_depth",
         "must be at most 1000"},
        {"samples", [](Scene& s) { s.render.samples = 0; }, "/render/samples",
         "must be at least 1"},
        {"min_weight", [](Scene& s) { s.render.min_weight = -0.5; }, "/render/min_weight",
         "must not be negative"},
        {"min_weight NaN", [](Scene& s) { s.render.min_weight = kNaN; }, "/render/min_weight",
         "must be a finite number"},
        {"background",
         [](Scene& s) {
             s.render.background = {0, -1, 0};
         },
         "/render/background/1", "must not be negative"},
        {"adaptive threshold",
         [](Scene& s) {
             s.render.adaptive = AdaptiveSpec{0, 64};
         },
         "/render/adaptive/threshold", "must be greater than 0"},
        {"adaptive max_samples",
         [](Scene& s) {
             s.render.adaptive = AdaptiveSpec{0.01, 3};
         },
         "/render/adaptive/max_samples", "must be at least samples (4)"},
    });
    expect_accepted({
        {"max_depth 0", [](Scene& s) { s.render.max_depth = 0; }, "", ""},
        {"max_depth 1000", [](Scene& s) { s.render.max_depth = 1000; }, "", ""},
        {"min_weight 0", [](Scene& s) { s.render.min_weight = 0; }, "", ""},
        {"max_samples = samples",
         [](Scene& s) {
             s.render.adaptive = AdaptiveSpec{0.01, 4};
         },
         "", ""},
    });
}

TEST(Validate, Ambient) {
    expect_refused({{"negative",
                     [](Scene& s) {
                         s.ambient = {-0.1, 0, 0};
                     },
                     "/ambient/0", "must not be negative"}});
}

TEST(Validate, Materials) {
    auto m = [](Scene& s) -> Material& { return s.materials.at("m"); };
    expect_refused({
        {"color",
         [&](Scene& s) {
             m(s).color = {1, 1, -1};
         },
         "/materials/m/color/2", "must not be negative"},
        {"diffuse", [&](Scene& s) { m(s).diffuse = -1; }, "/materials/m/diffuse",
         "must not be negative"},
        {"specular", [&](Scene& s) { m(s).specular = -1; }, "/materials/m/specular",
         "must not be negative"},
        {"shininess", [&](Scene& s) { m(s).shininess = 0; }, "/materials/m/shininess",
         "must be greater than 0"},
        {"reflectivity", [&](Scene& s) { m(s).reflectivity = -0.1; }, "/materials/m/reflectivity",
         "must not be negative"},
        {"transparency", [&](Scene& s) { m(s).transparency = -0.1; }, "/materials/m/transparency",
         "must not be negative"},
        {"ior", [&](Scene& s) { m(s).ior = 0; }, "/materials/m/ior", "must be greater than 0"},
        {"ior infinite", [&](Scene& s) { m(s).ior = kInf; }, "/materials/m/ior",
         "must be a finite number"},
        {"pattern size", [&](Scene& s) { m(s).pattern->size = 0; }, "/materials/m/pattern/size",
         "must be greater than 0"},
        {"pattern color",
         [&](Scene& s) {
             m(s).pattern->color = {0, 0, -1};
         },
         "/materials/m/pattern/color/2", "must not be negative"},
        {"inline",
         [](Scene& s) {
             Material inline_material;
             inline_material.diffuse = kNaN;
             object<Plane>(s, 1).material = inline_material;
         },
         "/objects/1/material/diffuse", "must be a finite number"},
    });
}

TEST(Validate, MaterialNamesMustExist) {
    expect_refused(
        {{"misspelt", [](Scene& s) { object<Plane>(s, 1).material = std::string("glas"); },
          "/objects/1/material", "unknown material \"glas\""}});
}

TEST(Validate, EscapesMaterialNamesInPointers) {
    expect_refused({{"a/b~c",
                     [](Scene& s) {
                         Material m;
                         m.ior = -1;
                         s.materials["a/b~c"] = m;
                     },
                     "/materials/a~1b~0c/ior", "must be greater than 0"}});
}

TEST(Validate, Lights) {
    auto rect = [](Scene& s) -> RectLight& { return std::get<RectLight>(s.lights[1]); };
    expect_refused({
        {"point color",
         [](Scene& s) {
             std::get<PointLight>(s.lights[0]).color = {-1, 0, 0};
         },
         "/lights/0/color/0", "must not be negative"},
        {"point intensity", [](Scene& s) { std::get<PointLight>(s.lights[0]).intensity = -1; },
         "/lights/0/intensity", "must not be negative"},
        {"point position", [](Scene& s) { std::get<PointLight>(s.lights[0]).position.x = kNaN; },
         "/lights/0/position/0", "must be a finite number"},
        {"rect intensity", [&](Scene& s) { rect(s).intensity = -1; }, "/lights/1/intensity",
         "must not be negative"},
        {"rect samples", [&](Scene& s) { rect(s).samples = 0; }, "/lights/1/samples",
         "must be at least 1"},
        {"rect edge_u",
         [&](Scene& s) {
             rect(s).edge_u = {0, 0, 0};
         },
         "/lights/1/edge_u", "must not be zero"},
        {"rect edge_v",
         [&](Scene& s) {
             rect(s).edge_v = {0, 0, 0};
         },
         "/lights/1/edge_v", "must not be zero"},
        {"rect parallel",
         [&](Scene& s) {
             rect(s).edge_v = {-2, 0, 0};
         },
         "/lights/1/edge_v", "must not be parallel to edge_u"},
        {"rect adaptive negative", [&](Scene& s) { rect(s).adaptive = -1; }, "/lights/1/adaptive",
         "must be from 0 to 4"},
        {"rect adaptive too high", [&](Scene& s) { rect(s).adaptive = 5; }, "/lights/1/adaptive",
         "must be from 0 to 4"},
    });
}

TEST(Validate, Spheres) {
    expect_refused({
        {"zero radius", [](Scene& s) { object<Sphere>(s, 0).radius = 0; }, "/objects/0/radius",
         "must be greater than 0"},
        {"negative radius", [](Scene& s) { object<Sphere>(s, 0).radius = -1; }, "/objects/0/radius",
         "must be greater than 0"},
        {"infinite radius", [](Scene& s) { object<Sphere>(s, 0).radius = kInf; },
         "/objects/0/radius", "must be a finite number"},
        {"NaN center", [](Scene& s) { object<Sphere>(s, 0).center.y = kNaN; },
         "/objects/0/center/1", "must be a finite number"},
    });
}

TEST(Validate, Planes) {
    expect_refused({{"zero normal",
                     [](Scene& s) {
                         object<Plane>(s, 1).normal = {0, 0, 0};
                     },
                     "/objects/1/normal", "must not be zero"}});
}

TEST(Validate, Polygons) {
    auto set = [](std::vector<Vec3> v) {
        return [v](Scene& s) { object<Polygon>(s, 2).vertices = v; };
    };
    expect_refused({
        {"two vertices", set({{0, 0, 0}, {1, 0, 0}}), "/objects/2/vertices",
         "must have at least 3 vertices"},
        {"empty", set({}), "/objects/2/vertices", "must have at least 3 vertices"},
        {"repeated vertex", set({{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}}),
         "/objects/2/vertices/2", "repeats the vertex before it"},
        {"collinear", set({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}), "/objects/2/vertices",
         "encloses no area: its vertices all lie on one line"},
        {"not coplanar", set({{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 1}}), "/objects/2/vertices/0",
         "is 0.235702 off the plane of the polygon; vertices must be coplanar within 1e-6 of its "
         "size (3)"},
        {"self-intersecting", set({{0, 0, 0}, {4, 4, 0}, {4, 0, 0}, {0, 1, 0}}),
         "/objects/2/vertices",
         "edges 0 and 2 meet; a polygon must be simple (edges meet only at their shared "
         "vertices)"},
        {"NaN vertex", set({{0, 0, 0}, {1, 0, kNaN}, {0, 1, 0}}), "/objects/2/vertices/1/2",
         "must be a finite number"},
    });
    expect_accepted(
        {{"concave", set({{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {2, 1, 0}, {0, 4, 0}}), "", ""}});
}

TEST(Validate, Triangles) {
    auto tri = [](Scene& s) -> Triangle& { return object<Triangle>(s, 3); };
    expect_refused({
        {"collinear",
         [&](Scene& s) {
             tri(s).vertices = {Vec3{0, 0, 0}, Vec3{1, 1, 1}, Vec3{3, 3, 3}};
         },
         "/objects/3/vertices", "must not be collinear"},
        {"repeated vertex",
         [&](Scene& s) {
             tri(s).vertices = {Vec3{0, 0, 0}, Vec3{0, 0, 0}, Vec3{0, 1, 0}};
         },
         "/objects/3/vertices", "must not be collinear"},
        {"zero normal",
         [&](Scene& s) {
             tri(s).normals = {{Vec3{0, 0, 1}, Vec3{0, 0, 1}, Vec3{0, 0, 0}}};
         },
         "/objects/3/normals/2", "must not be zero"},
        {"infinite vertex", [&](Scene& s) { tri(s).vertices[1].x = -kInf; },
         "/objects/3/vertices/1/0", "must be a finite number"},
    });
    // Collinear means an exactly zero cross product: a thin sliver is still a triangle.
    expect_accepted({{"sliver",
                      [&](Scene& s) {
                          tri(s).vertices = {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{2, 1e-300, 0}};
                      },
                      "", ""}});
}

TEST(Validate, MeshIndicesInRange) {
    expect_refused({{"index past the end",
                     [](Scene& s) {
                         object<Mesh>(s, 4).triangles[1] = {0, 1, 3};
                     },
                     "/objects/4/triangles/1/2", "index 3 is out of range (3 positions)"}});
}

TEST(Validate, MeshNormals) {
    expect_refused({
        {"one too few",
         [](Scene& s) {
             object<Mesh>(s, 4).normals = {{0, 0, 1}, {0, 0, 1}};
         },
         "/objects/4/normals", "must have one normal per position (3 positions, 2 normals)"},
        {"zero normal",
         [](Scene& s) {
             object<Mesh>(s, 4).normals = {{0, 0, 1}, {0, 0, 0}, {0, 0, 1}};
         },
         "/objects/4/normals/1", "must not be zero"},
    });
}

TEST(Validate, MeshTransform) {
    auto t = [](Scene& s) -> MeshTransform& { return object<Mesh>(s, 4).transform; };
    expect_refused({
        {"zero scale",
         [&](Scene& s) {
             t(s).scale = {0, 0, 0};
         },
         "/objects/4/transform/scale", "must not be zero"},
        {"zero scale component",
         [&](Scene& s) {
             t(s).scale = {1, 0, 1};
         },
         "/objects/4/transform/scale/1", "must not be zero"},
        {"NaN rotate", [&](Scene& s) { t(s).rotate.x = kNaN; }, "/objects/4/transform/rotate/0",
         "must be a finite number"},
        {"infinite translate", [&](Scene& s) { t(s).translate.z = kInf; },
         "/objects/4/transform/translate/2", "must be a finite number"},
    });
    // A negative scale mirrors the mesh, which is allowed.
    expect_accepted({{"mirror", [&](Scene& s) { t(s).scale = {-1, 1, 1}; }, "", ""}});
}

TEST(Validate, MeshZeroAreaTrianglesAreNotErrors) {
    expect_accepted({{"repeated index",
                      [](Scene& s) {
                          object<Mesh>(s, 4).triangles[0] = {0, 0, 1};
                      },
                      "", ""}});
}

TEST(Validate, ObjMeshProblemsPointAtTheObjText) {
    auto obj_mesh = [](Scene& s) -> Mesh& {
        Mesh& m = object<Mesh>(s, 4);
        m.from_obj = true;
        m.normals = {{0, 0, 1}};
        m.normal_indices = {{0, 0, 0}, {Mesh::kNoNormals, Mesh::kNoNormals, Mesh::kNoNormals}};
        return m;
    };
    // A zero normal is the OBJ reader's stand-in for a vn that cannot shade (it warns): the
    // World shades the triangles naming it flat.
    expect_accepted({{"valid", [&](Scene& s) { obj_mesh(s); }, "", ""},
                     {"zero normal",
                      [&](Scene& s) {
                          obj_mesh(s).normals[0] = {0, 0, 0};
                      },
                      "", ""}});
    expect_refused({
        {"vertex index",
         [&](Scene& s) {
             obj_mesh(s).triangles[1] = {0, 7, 1};
         },
         "/objects/4/obj", "triangle 1: index 7 is out of range (3 positions)"},
        {"normal index",
         [&](Scene& s) {
             obj_mesh(s).normal_indices[1] = {0, 0, 1};
         },
         "/objects/4/obj", "triangle 1: normal index 1 is out of range (1 normals)"},
    });
}

TEST(Validate, ReportsTheFirstProblemInDocumentOrder) {
    Scene s = full_scene();
    object<Sphere>(s, 0).radius = 0;
    s.camera.fov = 0;
    EXPECT_EQ(validate(s)->path, "/camera/fov");
}

TEST(Validate, NeverCrashesOnOddScenes) {
    Scene s;
    s.objects.push_back(Polygon{});
    s.objects.push_back(Mesh{});
    s.objects.push_back(Triangle{});
    EXPECT_EQ(validate(s)->path, "/objects/0/vertices");
    s.objects.erase(s.objects.begin());
    EXPECT_EQ(validate(s)->path, "/objects/1/vertices");  // the default triangle is a point

    Scene huge = full_scene();
    object<Polygon>(huge, 2).vertices = {{-1e308, -1e308, 0}, {1e308, -1e308, 0}, {0, 1e308, 0}};
    object<Triangle>(huge, 3).vertices = {Vec3{-1e308, 0, 0}, Vec3{1e308, 0, 0}, Vec3{0, 1e308, 0}};
    object<Sphere>(huge, 0).radius = 1e308;
    (void)validate(huge);  // any answer, but an answer
}

TEST(Validate, AcceptsAMillionTriangleMesh) {
    Scene s;
    Mesh mesh;
    constexpr std::uint32_t kSide = 708;  // about 1,000,000 triangles
    for (std::uint32_t y = 0; y <= kSide; ++y) {
        for (std::uint32_t x = 0; x <= kSide; ++x)
            mesh.positions.push_back({double(x), double(y), 0});
    }
    for (std::uint32_t y = 0; y < kSide; ++y) {
        for (std::uint32_t x = 0; x < kSide; ++x) {
            const std::uint32_t i = y * (kSide + 1) + x;
            mesh.triangles.push_back({i, i + 1, i + kSide + 1});
            mesh.triangles.push_back({i + 1, i + kSide + 2, i + kSide + 1});
        }
    }
    mesh.normals.assign(mesh.positions.size(), Vec3{0, 0, 1});
    s.objects.push_back(std::move(mesh));
    EXPECT_FALSE(validate(s).has_value());
}

}  // namespace
}  // namespace tessera
