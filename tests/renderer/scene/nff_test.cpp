// NFF text into Scene values (docs/nff.md): each entity, the choices where the spec is silent,
// and every error with its line and entity.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <iostream>
#include <sstream>
#include <string>
#include <variant>

#include "core/polygon.h"
#include "scene_files.h"
#include "tessera/nff.h"
#include "tessera/render.h"
#include "tessera/world.h"

namespace tessera {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint32_t kNo = Mesh::kNoNormals;

double tan_half(double fov_degrees) {
    return std::tan(fov_degrees / 2 * kPi / 180);
}

Scene parse_ok(std::string_view text) {
    auto scene = parse_nff(text);
    EXPECT_TRUE(scene.has_value()) << (scene ? "" : scene.error().message) << "\nin:\n" << text;
    return scene ? std::move(scene).value() : Scene{};
}

SceneError parse_error(std::string_view text) {
    auto scene = parse_nff(text);
    EXPECT_FALSE(scene.has_value()) << "accepted:\n" << text;
    return scene ? SceneError{} : scene.error();
}

template <class T>
std::vector<T> objects_of(const Scene& scene) {
    std::vector<T> found;
    for (const Object& o : scene.objects) {
        if (const auto* t = std::get_if<T>(&o)) found.push_back(*t);
    }
    return found;
}

std::string material_name(const MaterialRef& ref) {
    if (const auto* name = std::get_if<std::string>(&ref)) return *name;
    return std::holds_alternative<std::monostate>(ref) ? "<default>" : "<inline>";
}

constexpr const char* kView =
    "v\n"
    "from 1 2 -5\n"
    "at 0 1 0\n"
    "up 0 1 0\n"
    "angle 45\n"
    "hither 0.5\n"
    "resolution 512 256\n";

// ---- the view

TEST(NffReader, ReadsTheViewIntoCameraAndImage) {
    const Scene s = parse_ok(kView);
    EXPECT_EQ(s.camera.position, (Vec3{1, 2, -5}));
    EXPECT_EQ(s.camera.look_at, (Vec3{0, 1, 0}));
    EXPECT_EQ(s.camera.up, (Vec3{0, 1, 0}));
    EXPECT_EQ(s.image.width, 512);
    EXPECT_EQ(s.image.height, 256);
}

TEST(NffReader, AngleBetweenRowCentresBecomesAnEdgeToEdgeFov) {
    // The outermost row centres lie (H - 1) / H of the way to the edges.
    const Scene square =
        parse_ok("v\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 512 512\n");
    EXPECT_NEAR(tan_half(square.camera.fov), std::tan(22.5 * kPi / 180) * 512 / 511, 1e-14);
    EXPECT_GT(square.camera.fov, 45);
    EXPECT_LT(square.camera.fov, 45.2);
    // Not square: the angle spans the rows (vertical), like the scene format's fov.
    const Scene wide = parse_ok(kView);
    EXPECT_NEAR(tan_half(wide.camera.fov), std::tan(22.5 * kPi / 180) * 256 / 255, 1e-14);
    // One row has no outermost rows to measure between: the angle is the fov.
    const Scene one =
        parse_ok("v\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 30\nhither 1\nresolution 8 1\n");
    EXPECT_EQ(one.camera.fov, 30);
}

TEST(NffReader, ViewLinesMayComeInAnyOrderAndHitherMayBeLeftOut) {
    const Scene s = parse_ok("v\nresolution 10 20\nangle 60\nup 0 0 1\nat 1 1 1\nfrom 5 5 5\n");
    EXPECT_EQ(s.camera.position, (Vec3{5, 5, 5}));
    EXPECT_EQ(s.camera.up, (Vec3{0, 0, 1}));
    EXPECT_EQ(s.image.width, 10);
    EXPECT_EQ(s.image.height, 20);
}

TEST(NffReader, WithoutAViewTheSceneFormatDefaultsHold) {
    const Scene s = parse_ok("s 0 0 0 1\n");
    EXPECT_EQ(s.image.width, ImageSpec{}.width);
    EXPECT_EQ(s.camera.fov, CameraSpec{}.fov);
}

TEST(NffReader, RenderDefaultsAndNoAmbient) {
    const Scene s = parse_ok(kView);
    EXPECT_EQ(s.render.max_depth, 5);
    EXPECT_EQ(s.render.samples, 1);
    EXPECT_EQ(s.render.min_weight, RenderSettings{}.min_weight);
    EXPECT_EQ(s.ambient, (Color{0, 0, 0}));
    EXPECT_EQ(s.render.background, (Color{0, 0, 0}));
}

// ---- background, lights, materials

TEST(NffReader, BackgroundColour) {
    EXPECT_EQ(parse_ok("b 0.078 0.361 0.753\n").render.background, (Color{0.078, 0.361, 0.753}));
}

TEST(NffReader, UncolouredLightsShareOneOverSqrtN) {
    const Scene s = parse_ok("l 1 2 3\nl -1 0 0\nl 0 5 0\n");
    ASSERT_EQ(s.lights.size(), 3u);
    for (const Light& light : s.lights) {
        const auto& p = std::get<PointLight>(light);
        EXPECT_DOUBLE_EQ(p.intensity, 1 / std::sqrt(3.0));
        EXPECT_EQ(p.color, (Color{1, 1, 1}));
    }
    EXPECT_EQ(std::get<PointLight>(s.lights[0]).position, (Vec3{1, 2, 3}));
}

TEST(NffReader, AColouredLightHasIntensityOneAndNCountsEveryLight) {
    const Scene s = parse_ok("l 0 0 0 1 0.5 0.25\nl 1 1 1\n");
    const auto& coloured = std::get<PointLight>(s.lights[0]);
    EXPECT_EQ(coloured.color, (Color{1, 0.5, 0.25}));
    EXPECT_EQ(coloured.intensity, 1);
    EXPECT_DOUBLE_EQ(std::get<PointLight>(s.lights[1]).intensity, 1 / std::sqrt(2.0));
}

TEST(NffReader, MaterialLineMapsOntoTheMaterialModel) {
    const Scene s = parse_ok("s 0 0 0 1\nf 1 0.5 0.25 0.7 0.3 40 0.2 1.5\ns 3 0 0 1\n");
    const auto spheres = objects_of<Sphere>(s);
    ASSERT_EQ(spheres.size(), 2u);
    EXPECT_EQ(material_name(spheres[0].material), "<default>");
    ASSERT_EQ(material_name(spheres[1].material), "f1");
    const Material& m = s.materials.at("f1");
    EXPECT_EQ(m.color, (Color{1, 0.5, 0.25}));
    EXPECT_EQ(m.diffuse, 0.7);
    EXPECT_EQ(m.specular, 0.3);
    EXPECT_EQ(m.reflectivity, 0.3);  // Ks is also the mirror weight
    EXPECT_EQ(m.shininess, 40);
    EXPECT_EQ(m.transparency, 0.2);
    EXPECT_EQ(m.ior, 1.5);
    EXPECT_FALSE(m.pattern.has_value());
}

TEST(NffReader, RepeatedMaterialLinesShareOneMaterial) {
    const Scene s = parse_ok(
        "f 1 0 0 1 0 1 0 1\ns 0 0 0 1\nf 0 1 0 1 0 1 0 1\ns 1 0 0 1\n"
        "f 1 0 0 1 0 1 0 1\ns 2 0 0 1\n");
    EXPECT_EQ(s.materials.size(), 2u);
    const auto spheres = objects_of<Sphere>(s);
    EXPECT_EQ(material_name(spheres[0].material), "f1");
    EXPECT_EQ(material_name(spheres[1].material), "f2");
    EXPECT_EQ(material_name(spheres[2].material), "f1");
}

TEST(NffReader, UnusedIorAndShineOfZeroReadAsDefaults) {
    // teapot.nff writes "T ior" as "0 0"; with T = 0 the index is never used.
    const Scene s = parse_ok("f 1 1 1 0.5 0.5 4.8 0 0\nf 1 1 1 1 0 0 0 1\n");
    EXPECT_EQ(s.materials.at("f1").ior, 1);
    EXPECT_EQ(s.materials.at("f1").shininess, 4.8);
    EXPECT_EQ(s.materials.at("f2").shininess, Material{}.shininess);
}

// ---- objects

TEST(NffReader, Sphere) {
    const auto spheres = objects_of<Sphere>(parse_ok("s 1 -2 3.5 0.25\n"));
    ASSERT_EQ(spheres.size(), 1u);
    EXPECT_EQ(spheres[0].center, (Vec3{1, -2, 3.5}));
    EXPECT_EQ(spheres[0].radius, 0.25);
}

TEST(NffReader, APlanarPolygonStaysAPolygon) {
    const Scene s = parse_ok("f 1 1 1 1 0 1 0 1\np 5\n0 0 0\n2 0 0\n2 2 0\n1 1 0\n0 2 0\n");
    const auto polygons = objects_of<Polygon>(s);
    ASSERT_EQ(polygons.size(), 1u);
    EXPECT_EQ(polygons[0].vertices.size(), 5u);
    EXPECT_EQ(polygons[0].vertices[3], (Vec3{1, 1, 0}));
    EXPECT_EQ(material_name(polygons[0].material), "f1");
    EXPECT_TRUE(objects_of<Mesh>(s).empty());
}

TEST(NffReader, ConsecutiveTrianglesOfOneMaterialShareOneMesh) {
    const Scene s = parse_ok(
        "f 1 1 1 1 0 1 0 1\n"
        "p 3\n0 0 0\n1 0 0\n0 1 0\n"
        "pp 3\n0 0 1 0 0 1\n1 0 1 0 0 1\n0 1 1 0 0 1\n"
        "pp 3\n0 0 2 0 0 1\n1 0 2 0 0 1\n0 1 2 0 0 1\n"
        "f 1 0 0 1 0 1 0 1\n"  // another material: a second mesh
        "p 3\n0 0 3\n1 0 3\n0 1 3\n"
        "s 0 0 0 1\n"  // another object in between: a third
        "p 3\n0 0 4\n1 0 4\n0 1 4\n");
    ASSERT_EQ(s.objects.size(), 4u);
    const auto meshes = objects_of<Mesh>(s);
    ASSERT_EQ(meshes.size(), 3u);
    EXPECT_EQ(meshes[0].triangles.size(), 3u);
    EXPECT_EQ(material_name(meshes[0].material), "f1");
    EXPECT_EQ(meshes[1].triangles.size(), 1u);
    EXPECT_EQ(material_name(meshes[1].material), "f2");
    EXPECT_EQ(meshes[2].triangles.size(), 1u);
    EXPECT_EQ(material_name(meshes[2].material), "f2");
    // The first mesh: a flat triangle, then two smooth ones.
    const Mesh& m = meshes[0];
    ASSERT_EQ(m.positions.size(), 9u);
    EXPECT_EQ(m.positions[4], (Vec3{1, 0, 1}));
    EXPECT_EQ(m.triangles[1], (Index3{3, 4, 5}));
    ASSERT_EQ(m.normal_indices.size(), 3u);
    EXPECT_EQ(m.normal_indices[0], (Index3{kNo, kNo, kNo}));
    EXPECT_EQ(m.normal_indices[1], (Index3{0, 1, 2}));
    EXPECT_EQ(m.normal_indices[2], (Index3{3, 4, 5}));
    EXPECT_EQ(m.normals[1], (Vec3{0, 0, 1}));
    // Meshes without any normal keep no normal indices.
    EXPECT_TRUE(meshes[1].normals.empty());
    EXPECT_TRUE(meshes[1].normal_indices.empty());
    EXPECT_FALSE(m.from_obj);
}

TEST(NffReader, PatchesBecomeAFanWithTheirVertexNormals) {
    const Scene s = parse_ok("pp 4\n0 0 0 0 0 1\n1 0 0 0 0.1 1\n1 1 0 0.1 0 1\n0 1 0 0 0 2\n");
    const auto meshes = objects_of<Mesh>(s);
    ASSERT_EQ(meshes.size(), 1u);
    EXPECT_EQ(meshes[0].triangles, (std::vector<Index3>{{0, 1, 2}, {0, 2, 3}}));
    EXPECT_EQ(meshes[0].normal_indices, (std::vector<Index3>{{0, 1, 2}, {0, 2, 3}}));
    EXPECT_EQ(meshes[0].normals[2], (Vec3{0.1, 0, 1}));
    EXPECT_EQ(meshes[0].normals[3], (Vec3{0, 0, 2}));  // as given: the World normalises
}

TEST(NffReader, AZeroNormalMakesItsTrianglesFlat) {
    const Scene s = parse_ok("pp 4\n0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 0\n");
    const Mesh m = objects_of<Mesh>(s).at(0);
    EXPECT_EQ(m.normals.size(), 3u);  // the zero one is not kept
    EXPECT_EQ(m.normal_indices, (std::vector<Index3>{{0, 1, 2}, {kNo, kNo, kNo}}));
    EXPECT_NO_THROW(World{s});
}

TEST(NffReader, AnInvalidPolygonIsFannedIntoTrianglesAndItsDegenerateOnesDropped) {
    // A repeated vertex (the closing one written out) and a non-planar quad: both refused as
    // polygons by the scene format, both read as triangles.
    const char* text =
        "p 5\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 0\n"
        "p 4\n0 0 5\n1 0 5\n1 1 5.5\n0 1 5\n";
    {
        auto v = std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}};
        ASSERT_TRUE(detail::polygon_problem(v).has_value());
    }
    const Scene s = parse_ok(text);
    EXPECT_TRUE(objects_of<Polygon>(s).empty());
    const auto meshes = objects_of<Mesh>(s);
    ASSERT_EQ(meshes.size(), 1u);
    EXPECT_EQ(meshes[0].triangles.size(), 3u + 2u);
    const World world(s);
    EXPECT_EQ(world.info().triangles_dropped, 1u);  // (0, 3, 4): the repeated vertex
    EXPECT_EQ(world.info().triangles, 4u);
}

TEST(NffReader, ATrianglePolygonJoinsTheMeshEvenWhenDegenerate) {
    const Scene s = parse_ok("p 3\n0 0 0\n1 0 0\n2 0 0\n");
    EXPECT_EQ(objects_of<Mesh>(s).at(0).triangles.size(), 1u);
    EXPECT_EQ(World(s).info().triangles_dropped, 1u);
}

// The distance of p from the line through a along the unit vector u.
double distance_from_axis(const Vec3& p, const Vec3& a, const Vec3& u) {
    const Vec3 d = p - a;
    return length(d - dot(d, u) * u);
}

TEST(NffReader, ConeIsAnOpenSmoothTessellatedMesh) {
    const Vec3 base{1, 2, 3}, apex{1, 2, 7};
    const double rb = 2, ra = 1;
    const Scene s = parse_ok("c\n1 2 3 2\n1 2 7 1\n");
    const auto meshes = objects_of<Mesh>(s);
    ASSERT_EQ(meshes.size(), 1u);
    const Mesh& m = meshes[0];
    ASSERT_EQ(m.positions.size(), 64u);  // 32 segments, a ring at each end
    ASSERT_EQ(m.triangles.size(), 64u);
    ASSERT_EQ(m.normals.size(), 64u);
    ASSERT_EQ(m.normal_indices.size(), 64u);
    const Vec3 u = normalize(apex - base);
    int at_base = 0, at_apex = 0;
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const Vec3& p = m.positions[i];
        const double along = dot(p - base, u);
        // Open: every vertex lies on one of the two rims, none on the axis (no caps).
        if (std::abs(along) < 1e-12) {
            ++at_base;
            EXPECT_NEAR(distance_from_axis(p, base, u), rb, 1e-12);
        } else {
            ++at_apex;
            EXPECT_NEAR(along, 4, 1e-12);
            EXPECT_NEAR(distance_from_axis(p, base, u), ra, 1e-12);
        }
    }
    EXPECT_EQ(at_base, 32);
    EXPECT_EQ(at_apex, 32);
    // Each normal is perpendicular to the surface line through its vertex, and points out.
    for (std::size_t i = 0; i < 32; ++i) {
        const Vec3 slant = m.positions[32 + i] - m.positions[i];
        const Vec3 radial = normalize(m.positions[i] - base - dot(m.positions[i] - base, u) * u);
        for (const std::size_t k : {i, 32 + i}) {
            const Vec3 n = normalize(m.normals[k]);
            EXPECT_NEAR(dot(n, normalize(slant)), 0, 1e-12) << k;
            EXPECT_GT(dot(n, radial), 0.9) << k;
        }
    }
    // Counter-clockwise seen from outside: each triangle's front agrees with its normals.
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        const Index3& tri = m.triangles[t];
        const Vec3 front = cross(m.positions[tri[1]] - m.positions[tri[0]],
                                 m.positions[tri[2]] - m.positions[tri[0]]);
        for (const std::uint32_t n : m.normal_indices[t])
            EXPECT_GT(dot(front, m.normals[n]), 0) << t;
    }
    EXPECT_EQ(World(s).info().triangles_dropped, 0u);
}

TEST(NffReader, ConeWithARadiusOfZeroComesToAPoint) {
    const Scene s = parse_ok("c\n0 0 0 1\n0 3 0 0\n");
    const Mesh m = objects_of<Mesh>(s).at(0);
    EXPECT_EQ(m.triangles.size(), 32u);  // one triangle a segment, none of zero area
    for (const Index3& t : m.triangles)
        EXPECT_EQ(m.positions[t[2]], (Vec3{0, 3, 0}));
    EXPECT_EQ(World(s).info().triangles_dropped, 0u);
    // The same upside down: the point at the base.
    const Mesh flipped = objects_of<Mesh>(parse_ok("c\n0 3 0 0\n0 0 0 1\n")).at(0);
    EXPECT_EQ(flipped.triangles.size(), 32u);
    for (std::size_t t = 0; t < flipped.triangles.size(); ++t) {
        const Index3& tri = flipped.triangles[t];
        EXPECT_EQ(flipped.positions[tri[0]], (Vec3{0, 3, 0}));
        const Vec3 front = cross(flipped.positions[tri[1]] - flipped.positions[tri[0]],
                                 flipped.positions[tri[2]] - flipped.positions[tri[0]]);
        for (const std::uint32_t n : flipped.normal_indices[t])
            EXPECT_GT(dot(front, flipped.normals[n]), 0) << t;
    }
}

TEST(NffReader, CylinderNormalsAreRadial) {
    const Mesh m = objects_of<Mesh>(parse_ok("c\n0 0 0 0.5\n2 0 0 0.5\n")).at(0);
    for (std::size_t i = 0; i < m.normals.size(); ++i) {
        EXPECT_NEAR(m.normals[i].x, 0, 1e-12);
        const Vec3 radial{0, m.positions[i].y, m.positions[i].z};
        EXPECT_NEAR(length(cross(normalize(m.normals[i]), normalize(radial))), 0, 1e-12);
    }
}

// ---- text

TEST(NffReader, ANumberTooSmallForADoubleReadsAsZero) {
    EXPECT_EQ(objects_of<Sphere>(parse_ok("s 0 0 1e-400 1\n")).at(0).center, (Vec3{0, 0, 0}));
}

TEST(NffReader, CommentsBlankLinesTabsCrlfAndFreeFormNumbers) {
    const auto spheres = objects_of<Sphere>(
        parse_ok("# a comment\r\n\r\n   \t\ns\t+1  .5e1 -2.  0.25   # trailing comment\r\n"
                 "p 3 # count\n# a comment inside the vertex list\n0 0 0\n\n1E0 0 0\n0 1 0\n"));
    ASSERT_EQ(spheres.size(), 1u);
    EXPECT_EQ(spheres[0].center, (Vec3{1, 5, -2}));
    EXPECT_EQ(spheres[0].radius, 0.25);
}

// ---- errors: syntax (malformed_nff), each naming its line and entity

struct SyntaxCase {
    const char* text;
    int line;
    const char* message;
};

TEST(NffReader, SyntaxErrorsNameTheLineAndEntity) {
    const SyntaxCase cases[] = {
        {"s 0 0 0 1\nx 1 2 3\n", 2,
         "line 2 (x): unknown entity (expected v, b, l, f, c, s, p or pp)"},
        {"from 0 0 0\n", 1,
         "line 1 (from): belongs to a view: allowed only in the lines right after a 'v'"},
        {"s 0 0 0\n", 1, "line 1 (s): expected 4 numbers (x y z radius), found 3"},
        {"\ns 0 0 0 1 2\n", 2, "line 2 (s): expected 4 numbers (x y z radius), found 5"},
        {"s 0 0 a 1\n", 1, "line 1 (s): 'a' is not a number"},
        {"s 0 0 1,5 1\n", 1, "line 1 (s): '1,5' is not a number"},
        {"s 0 0 inf 1\n", 1, "line 1 (s): 'inf' is not a finite number"},
        {"s 0 0 nan 1\n", 1, "line 1 (s): 'nan' is not a finite number"},
        {"s 0 0 1e400 1\n", 1, "line 1 (s): '1e400' is not a finite number"},
        {"b 0 0\n", 1, "line 1 (b): expected 3 numbers (r g b), found 2"},
        {"b 0 0 0\nb 1 1 1\n", 2, "line 2 (b): a second background (the first is on line 1)"},
        {"l 0 0 0 1\n", 1, "line 1 (l): expected 3 numbers (x y z) or 6 (x y z r g b), found 4"},
        {"l 0 0 0 1 1 x\n", 1, "line 1 (l): 'x' is not a number"},
        {"f 1 1 1 1 0 1 0\n", 1,
         "line 1 (f): expected 8 numbers (r g b Kd Ks Shine T ior), found 7"},
        {"v\nfrom 0 0 -5\n", 1,
         "line 1 (v): the view lacks at, up, angle, resolution (the file ends)"},
        {"v\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 40\ns 0 0 0 1\n", 1,
         "line 1 (v): the view lacks resolution (its lines must follow the 'v')"},
        {"v 1\n", 1,
         "line 1 (v): expected nothing after 'v' (its numbers go on the lines that "
         "follow it), found '1'"},
        {"v\nfrom 0 0 -5\nfrom 0 0 -4\n", 3,
         "line 3 (from): given twice in the view (first on line 2)"},
        {"v\nfrom 0 0\n", 2, "line 2 (from): expected 3 numbers (x y z), found 2"},
        {"v\nangle 40 50\n", 2, "line 2 (angle): expected 1 number (degrees), found 2"},
        {"v\nresolution 512.5 512\n", 2,
         "line 2 (resolution): width and height must be whole numbers of pixels"},
        {"s 0 0 0 1\n"
         "v\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 45\nresolution 8 8\nv\n",
         8, "line 8 (v): a second view (the first is on line 2)"},
        {"p 4\n0 0 0\n1 0 0\n", 1, "line 1 (p): the file ends after 2 of 4 vertices"},
        {"pp 3\n", 1, "line 1 (pp): the file ends after 0 of 3 vertices"},
        {"p\n", 1, "line 1 (p): expected 1 number (the vertex count), found 0"},
        {"p 3 0 0 0\n", 1, "line 1 (p): the file ends after 1 of 3 vertices"},
        {"p 2\n0 0 0\n1 0 0\n", 1,
         "line 1 (p): the vertex count must be a whole number of at least 3, found '2'"},
        {"pp 3.5\n", 1,
         "line 1 (pp): the vertex count must be a whole number of at least 3, found '3.5'"},
        {"p x\n", 1,
         "line 1 (p): the vertex count must be a whole number of at least 3, found 'x'"},
        {"p 3\n0 0 0\n# note\n1 0\ns 0 0 0 1\n", 4,
         "line 4 (p): vertex 2 of 3: expected 3 numbers (x y z), found 2"},
        {"pp 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0\n", 4,
         "line 4 (pp): vertex 3 of 3: expected 6 numbers (x y z nx ny nz), found 3"},
        {"p 3\n0 0 0\n1 0 0\ns 0 0 0 1\n", 4,
         "line 4 (p): vertex 3 of 3: expected 3 numbers (x y z), found the entity 's' (the count "
         "on line 1 is 3)"},
        {"c\n0 0 0 1\n", 1, "line 1 (c): the file ends before the apex line"},
        {"c\n", 1, "line 1 (c): the file ends before the base line"},
        {"c 0 0 0 1\n", 1, "line 1 (c): the file ends before the apex line"},
        {"c\n0 0 0 1\n0 1 0\n", 3, "line 3 (c): expected 4 numbers (apex x y z radius), found 3"},
    };
    for (const SyntaxCase& c : cases) {
        const SceneError e = parse_error(c.text);
        EXPECT_EQ(e.code, ErrorCode::malformed_nff) << c.text;
        EXPECT_EQ(e.line, c.line) << c.text;
        EXPECT_EQ(e.message, c.message) << c.text;
        EXPECT_EQ(e.path, "") << c.text;
    }
}

// ---- numbers on any lines, as the SPD's readnff.c reads them

void expect_same_meshes(const Scene& a, const Scene& b) {
    const auto ma = objects_of<Mesh>(a), mb = objects_of<Mesh>(b);
    ASSERT_EQ(ma.size(), mb.size());
    for (std::size_t i = 0; i < ma.size(); ++i) {
        EXPECT_EQ(ma[i].positions, mb[i].positions);
        EXPECT_EQ(ma[i].normals, mb[i].normals);
        EXPECT_EQ(ma[i].triangles, mb[i].triangles);
        EXPECT_EQ(ma[i].normal_indices, mb[i].normal_indices);
        EXPECT_EQ(material_name(ma[i].material), material_name(mb[i].material));
    }
}

TEST(NffReader, TheSpdOneLineConeAndCylinderReadAsTheThreeLineForm) {
    // lib_output_cylcone in the SPD's libpr2.c writes all eight numbers after the `c`.
    const Scene cone = parse_ok("f 1 0 0 1 0 1 0 1\nc 0 0 0 1 0 1 0 0.5\n");
    const Scene cylinder = parse_ok("c 0 0 0 1 0 1 0 1\n");
    ASSERT_EQ(objects_of<Mesh>(cone).size(), 1u);
    EXPECT_EQ(objects_of<Mesh>(cone)[0].positions.size(), 64u);
    expect_same_meshes(cone, parse_ok("f 1 0 0 1 0 1 0 1\nc\n0 0 0 1\n0 1 0 0.5\n"));
    expect_same_meshes(cylinder, parse_ok("c\n0 0 0 1\n0 1 0 1\n"));
    expect_same_meshes(cylinder, parse_ok("c 0 0 0\n1 0 1\n# between\n0 1\n"));
}

TEST(NffReader, PolygonVerticesMayShareOneLine) {
    const Scene lines = parse_ok("p 4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n");
    for (const char* text : {"p 4 0 0 0 1 0 0 1 1 0 0 1 0\n", "p 4\n0 0 0 1 0 0 1 1 0 0 1 0\n",
                             "p\n4 0 0 0 1 0\n0 1 1 0 0 1 0\n"}) {
        const auto polygons = objects_of<Polygon>(parse_ok(text));
        ASSERT_EQ(polygons.size(), 1u) << text;
        EXPECT_EQ(polygons[0].vertices, objects_of<Polygon>(lines).at(0).vertices) << text;
    }
    expect_same_meshes(parse_ok("pp 3 0 0 0 0 0 1 1 0 0 0 0 1 0 1 0 0 0 1\n"),
                       parse_ok("pp 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n"));
}

TEST(NffReader, ASphereLightMaterialAndViewMaySpanLines) {
    const auto spheres = objects_of<Sphere>(parse_ok("s 1 2\n3 0.5\ns\n4\n5\n6\n7\n"));
    ASSERT_EQ(spheres.size(), 2u);
    EXPECT_EQ(spheres[0].center, (Vec3{1, 2, 3}));
    EXPECT_EQ(spheres[0].radius, 0.5);
    EXPECT_EQ(spheres[1].center, (Vec3{4, 5, 6}));
    EXPECT_EQ(spheres[1].radius, 7);

    const Scene s = parse_ok(
        "v\nfrom 1 2\n-5\nat 0 1 0\nup 0 1 0\nangle\n45\nresolution 512\n256\n"
        "l 1 2 3\n0.5 0.25 1\nl 4 5 6\nf 1 1 1\n1 0 1 0 1\ns 0 0 0 1\n");
    const Scene one_line = parse_ok(std::string(kView) +
                                    "l 1 2 3 0.5 0.25 1\nl 4 5 6\nf 1 1 1 1 0 1 0 1\ns 0 0 0 1\n");
    EXPECT_EQ(s.camera.position, one_line.camera.position);
    EXPECT_EQ(s.camera.fov, one_line.camera.fov);
    EXPECT_EQ(s.image.width, 512);
    EXPECT_EQ(s.image.height, 256);
    ASSERT_EQ(s.lights.size(), 2u);
    EXPECT_EQ(std::get<PointLight>(s.lights[0]).color, (Color{0.5, 0.25, 1}));
    EXPECT_EQ(std::get<PointLight>(s.lights[1]).position, (Vec3{4, 5, 6}));
    EXPECT_EQ(std::get<PointLight>(s.lights[1]).intensity,
              std::get<PointLight>(one_line.lights[1]).intensity);
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials.at("f1").shininess, one_line.materials.at("f1").shininess);
}

TEST(NffReader, RunOnNumbersErrorsNameTheLineOfTheBadOrMissingWord) {
    const SyntaxCase cases[] = {
        // Missing at the end of the file: the line of the last word, comments after it aside.
        {"s 0 0\n0\n", 2, "line 2 (s): expected 4 numbers (x y z radius), found 3"},
        {"s 0 0\n0\n# the end\n\n", 2, "line 2 (s): expected 4 numbers (x y z radius), found 3"},
        {"c 0 0 0 1 0 1\n0\n", 2, "line 2 (c): expected 4 numbers (apex x y z radius), found 3"},
        {"p 3 0 0 0 1 0 0\n0 1\n", 2,
         "line 2 (p): vertex 3 of 3: expected 3 numbers (x y z), found 2"},
        {"l 1 2 3\n4\n", 2, "line 2 (l): expected 3 numbers (x y z) or 6 (x y z r g b), found 4"},
        // Missing before the next entity: the line where the numbers stop.
        {"c 0 0 0 1\n0 1\ns 0 0 0 1\n", 2,
         "line 2 (c): expected 4 numbers (apex x y z radius), found 2"},
        {"v\nfrom 0 0\nat 0 0 0\n", 2, "line 2 (from): expected 3 numbers (x y z), found 2"},
        // A word that is not a number: its own line.
        {"s 0 0\n0 x\n", 2, "line 2 (s): 'x' is not a number"},
        {"c 0 0 0 1\n0 1 zero 0.5\n", 2, "line 2 (c): 'zero' is not a number"},
        {"p 3\n0 0 0 1 0 0\n0 1 q\n", 3, "line 3 (p): vertex 3 of 3: 'q' is not a number"},
        // Too many: counted on the line of the last number; an entity begins a line.
        {"c 0 0 0 1 0 1 0 0.5 9\n", 1,
         "line 1 (c): expected 4 numbers (apex x y z radius), found 5"},
        {"s 0 0\n0 1 s 1 1 1 1\n", 2, "line 2 (s): expected 4 numbers (x y z radius), found 9"},
    };
    for (const SyntaxCase& c : cases) {
        const SceneError e = parse_error(c.text);
        EXPECT_EQ(e.code, ErrorCode::malformed_nff) << c.text;
        EXPECT_EQ(e.line, c.line) << c.text;
        EXPECT_EQ(e.message, c.message) << c.text;
    }
}

TEST(NffReader, ALongUnknownWordIsCutShortInTheMessage) {
    const SceneError e = parse_error(std::string(200, 'z') + " 1\n");
    EXPECT_EQ(e.message, "line 1 (" + std::string(40, 'z') +
                             "): unknown entity (expected v, b, l, f, c, s, p or pp)");
}

// ---- errors: rules of the scene format (invalid_scene), named at the NFF line

constexpr const char* kViewHead = "v\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\n";

TEST(NffReader, RuleBreakingValuesAreNamedAtTheirNffLine) {
    const std::string view = kViewHead;
    const SyntaxCase cases[] = {
        {"s 0 0 0 1\ns 1 1 1 0\n", 2, "line 2 (s): radius must be greater than 0"},
        {"s 0 0 0 -1\n", 1,
         "line 1 (s): a negative radius (visible from the inside only) is not "
         "supported"},
        {"b 0 -1 0\n", 1, "line 1 (b): g must not be negative"},
        {"l 0 0 0\nl 1 1 1 0 0 -0.5\n", 2, "line 2 (l): b must not be negative"},
        {"s 0 0 0 1\nf 1 1 1 -0.5 0 1 0 1\ns 0 0 0 1\n", 2, "line 2 (f): Kd must not be negative"},
        {"f 1 1 1 1 0.5 0 0 1\n", 1, "line 1 (f): Shine must be greater than 0"},
        {"f 1 1 1 1 0 1 0.5 0\n", 1, "line 1 (f): ior must be greater than 0"},
        {"f 1 1 -1 1 0 1 0 1\n", 1, "line 1 (f): b must not be negative"},
        {"f 1 1 1 1 0 1 -0.5 1\n", 1, "line 1 (f): T must not be negative"},
        {"c\n0 0 0 -1\n0 1 0 1\n", 1,
         "line 1 (c): a negative radius (visible from the inside only) is not supported"},
        {"c\n0 0 0 0\n0 1 0 0\n", 1, "line 1 (c): the base and apex radii must not both be 0"},
        {"c\n0 1 0 1\n0 1 0 2\n", 1, "line 1 (c): the base and apex centres must differ"},
        {"c\n0 -1e308 0 1\n0 1e308 0 2\n", 1,
         "line 1 (c): the base and apex centres must be a finite distance apart"},
    };
    for (const SyntaxCase& c : cases) {
        const SceneError e = parse_error(c.text);
        EXPECT_EQ(e.code, ErrorCode::invalid_scene) << c.text;
        EXPECT_EQ(e.line, c.line) << c.text;
        EXPECT_EQ(e.message, c.message) << c.text;
        EXPECT_EQ(e.path, "") << c.text;
    }
}

TEST(NffReader, ViewRulesAreNamedAtTheirViewLine) {
    const SyntaxCase cases[] = {
        {"v\nfrom 0 0 -5\nat 0 0 -5\nup 0 1 0\nangle 45\nresolution 8 8\n", 3,
         "line 3 (at): must differ from the eye ('from')"},
        {"v\nfrom 0 0 -5\nat 0 0 0\nup 0 0 1\nangle 45\nresolution 8 8\n", 4,
         "line 4 (up): must not be parallel to the view direction"},
        {"v\nfrom 0 0 -5\nat 0 0 0\nup 0 0 0\nangle 45\nresolution 8 8\n", 4,
         "line 4 (up): must not be zero"},
        {"v\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 0\nresolution 8 8\n", 5,
         "line 5 (angle): must be greater than 0 and less than 180 degrees"},
        {"v\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 180\nresolution 8 8\n", 5,
         "line 5 (angle): must be greater than 0 and less than 180 degrees"},
        {"v\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 0 8\n", 7,
         "line 7 (resolution): width must be greater than 0"},
        {"v\nresolution 8 -8\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 45\n", 2,
         "line 2 (resolution): height must be greater than 0"},
    };
    for (const SyntaxCase& c : cases) {
        const SceneError e = parse_error(c.text);
        EXPECT_EQ(e.code, ErrorCode::invalid_scene) << c.text;
        EXPECT_EQ(e.line, c.line) << c.text;
        EXPECT_EQ(e.message, c.message) << c.text;
    }
}

// ---- dispatch

TEST(NffReader, LooksLikeNffByItsFirstWord) {
    EXPECT_TRUE(looks_like_nff("v\nfrom 0 0 0\n"));
    EXPECT_TRUE(looks_like_nff("  \n\t s 0 0 0 1\n"));
    EXPECT_TRUE(looks_like_nff("pp 3\n"));
    EXPECT_TRUE(looks_like_nff("# made by a generator\n"));
    EXPECT_TRUE(looks_like_nff("#\n"));
    EXPECT_TRUE(looks_like_nff("b#comment\n"));
    EXPECT_TRUE(looks_like_nff("\xEF\xBB\xBFv\n"));
    EXPECT_FALSE(looks_like_nff("{\"objects\": []}"));
    EXPECT_FALSE(looks_like_nff("  {}"));
    EXPECT_FALSE(looks_like_nff(""));
    EXPECT_FALSE(looks_like_nff(" \n "));
    EXPECT_FALSE(looks_like_nff("from 0 0 0\n"));
    EXPECT_FALSE(looks_like_nff("sphere\n"));
    EXPECT_FALSE(looks_like_nff("[1, 2]"));
}

TEST(NffReader, ParseSceneTextPicksTheReaderByNameOrText) {
    const std::string json =
        R"({"objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 2}]})";
    const std::string nff = "s 0 0 0 2\n";
    auto by_text = parse_scene_text(nff, "-");
    ASSERT_TRUE(by_text.has_value());
    EXPECT_EQ(objects_of<Sphere>(*by_text).size(), 1u);
    auto json_text = parse_scene_text(json, "scene.json");
    ASSERT_TRUE(json_text.has_value()) << json_text.error().message;
    EXPECT_EQ(json_text->render.min_weight, RenderSettings{}.min_weight);
    // The name wins over the text: a JSON text in a .nff file is read as NFF (and refused).
    auto named = parse_scene_text(json, "dir/SCENE.NFF");
    ASSERT_FALSE(named.has_value());
    EXPECT_EQ(named.error().code, ErrorCode::malformed_nff);
    // And NFF text is NFF whatever the name.
    EXPECT_TRUE(parse_scene_text(nff, "scene.json").has_value());
    auto bad_json = parse_scene_text("{\"objects\": [}", "-");
    ASSERT_FALSE(bad_json.has_value());
    EXPECT_EQ(bad_json.error().code, ErrorCode::malformed_json);
}

// ---- the SPD generators' output, in any line layout

// Scenes shaped like the SPD's rings, tree, mount, tetra and teapot (-t) at a small size, each
// entity written as the SPD's lib output routines write it (libpr1.c, libpr2.c, libini.c):
// `v` and its six lines, `b`, `l x y z`, `f` with eight numbers, `s` on one line, `c` with
// all eight numbers on one line, `p n` / `pp n` and a vertex a line.
class SpdWriter {
  public:
    std::string text;

    void view(double angle) {
        text += "v\nfrom " + g(2.1) + " " + g(1.3) + " " + g(1.7) + "\nat 0 0 0\nup 0 0 1\n";
        text += "angle " + g(angle) + "\nhither 1\nresolution 512 512\n";
    }
    void background(double r, double gr, double b) { line("b", {r, gr, b}); }
    void light(double x, double y, double z) { line("l", {x, y, z}); }
    void material(double r, double gr, double b, double kd, double ks, double t, double ior) {
        line("f", {r, gr, b, kd, ks, 3.0827, t, ior});
    }
    void sphere(double x, double y, double z, double radius) { line("s", {x, y, z, radius}); }
    void cone(double bx, double by, double bz, double br, double ax, double ay, double az,
              double ar) {
        line("c", {bx, by, bz, br, ax, ay, az, ar});
    }
    void polygon(const std::vector<Vec3>& vertices) {
        text += "p " + std::to_string(vertices.size()) + "\n";
        for (const Vec3& v : vertices)
            text += g(v.x) + " " + g(v.y) + " " + g(v.z) + "\n";
    }
    void patch(const std::vector<Vec3>& vertices, const std::vector<Vec3>& normals) {
        text += "pp " + std::to_string(vertices.size()) + "\n";
        for (std::size_t i = 0; i < vertices.size(); ++i) {
            const Vec3 &v = vertices[i], &n = normals[i];
            text += g(v.x) + " " + g(v.y) + " " + g(v.z) + " " + g(n.x) + " " + g(n.y) + " " +
                    g(n.z) + "\n";
        }
    }

  private:
    static std::string g(double x) {  // printf's %g, as the SPD writes every number
        char buffer[32];
        std::snprintf(buffer, sizeof buffer, "%g", x);
        return buffer;
    }
    void line(const char* entity, std::initializer_list<double> numbers) {
        text += entity;
        for (const double x : numbers)
            text += " " + g(x);
        text += "\n";
    }
};

// rings: pentagonal rings of cylinders with a sphere at each corner, against a background
// polygon, three lights.
std::string rings_like() {
    SpdWriter w;
    w.view(30);
    w.background(0, 0, 0);
    for (const double x : {4.0, -3.0, 1.0})
        w.light(x, 3, 4);
    w.material(1, 1, 1, 0.8, 0, 0, 0);
    w.polygon({{-12, -12, -0.5}, {12, -12, -0.5}, {12, 12, -0.5}, {-12, 12, -0.5}});
    for (int ring = 0; ring < 2; ++ring) {
        w.material(ring, 0.5, 1 - ring, 0.5, 0.5, 0, 0);
        for (int k = 0; k < 5; ++k) {
            const double a0 = 2 * kPi * k / 5, a1 = 2 * kPi * (k + 1) / 5, z = ring;
            w.sphere(std::cos(a0), std::sin(a0), z, 0.1);
            w.cone(std::cos(a0), std::sin(a0), z, 0.05, std::cos(a1), std::sin(a1), z, 0.05);
        }
    }
    return w.text;
}

// tree: branches as cones narrowing upward, leaves as spheres, a ground polygon, seven lights.
std::string tree_like() {
    SpdWriter w;
    w.view(45);
    w.background(0.078, 0.361, 0.753);
    for (int k = 0; k < 7; ++k)
        w.light(std::cos(k), std::sin(k), 5);
    w.material(0.55, 0.4, 0.2, 0.75, 0, 0, 0);
    w.cone(0, 0, 0, 0.2, 0, 0, 1, 0.1);
    w.cone(0, 0, 1, 0.1, 0.3, 0, 1.5, 0.05);
    w.cone(0, 0, 1, 0.1, -0.3, 0.1, 1.4, 0.05);
    w.material(0, 0.4, 0, 1, 0, 0, 0);
    w.sphere(0.3, 0, 1.5, 0.08);
    w.sphere(-0.3, 0.1, 1.4, 0.08);
    w.material(0.2, 0.6, 0.2, 1, 0, 0, 0);
    w.polygon({{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}});
    return w.text;
}

// mount: a fractal grid of triangles, four glass spheres over it, one light.
std::string mount_like() {
    SpdWriter w;
    w.view(60);
    w.background(0, 0, 0);
    w.light(-100, -100, 100);
    w.material(1, 0.9, 0.7, 0.5, 0, 0, 0);
    auto height = [](int i, int j) { return 0.1 * ((i * 7 + j * 13) % 5); };
    const int n = 4;
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            const double x = i, y = j;
            const Vec3 a{x, y, height(i, j)}, b{x + 1, y, height(i + 1, j)},
                c{x + 1, y + 1, height(i + 1, j + 1)}, d{x, y + 1, height(i, j + 1)};
            w.polygon({a, b, c});
            w.polygon({a, c, d});
        }
    }
    w.material(1, 1, 1, 0.1, 0.1, 0.9, 1.5);
    for (int k = 0; k < 4; ++k)
        w.sphere(0.5 + k, 2, 1.5, 0.4);
    return w.text;
}

// tetra: a recursive tetrahedral pyramid of triangles (level 1: four tetrahedra), one light.
std::string tetra_like() {
    SpdWriter w;
    w.view(45);
    w.background(0.078, 0.361, 0.753);
    w.light(1.9, 1.3, 1.7);
    w.material(1, 0.2, 0.2, 0.8, 0, 0, 0);
    const Vec3 corner[4] = {{1, 1, 1}, {-1, -1, 1}, {-1, 1, -1}, {1, -1, -1}};
    for (const Vec3& apex : corner) {
        Vec3 v[4];
        for (int k = 0; k < 4; ++k)
            v[k] = apex + 0.5 * (corner[k] - apex);
        w.polygon({v[0], v[1], v[2]});
        w.polygon({v[0], v[3], v[1]});
        w.polygon({v[0], v[2], v[3]});
        w.polygon({v[1], v[3], v[2]});
    }
    return w.text;
}

// teapot as `teapot -t` writes it: triangle patches with a normal per vertex.
std::string patches_like() {
    SpdWriter w;
    w.view(40);
    w.light(-3.1, 9.8, 12.1);
    w.light(11.3, 5.1, 8.8);
    w.material(1, 0.5, 0.2, 0.7, 0.3, 0, 0);
    for (int k = 0; k < 6; ++k) {
        const double a0 = 2 * kPi * k / 6, a1 = 2 * kPi * (k + 1) / 6;
        const Vec3 p0{std::cos(a0), std::sin(a0), 0}, p1{std::cos(a1), std::sin(a1), 0};
        w.patch({{0, 0, 1}, p0, p1}, {{0, 0, 1}, p0, p1});
    }
    return w.text;
}

bool is_keyword(std::string_view word) {
    for (const char* k : {"v", "from", "at", "up", "angle", "hither", "resolution", "b", "l", "f",
                          "c", "s", "p", "pp"}) {
        if (word == k) return true;
    }
    return false;
}

// The same words laid out anew: `every` numbers to a line, each keyword beginning a line (and
// `v` alone on its own); 0 puts an entity's numbers all on its own line.
std::string relayout(const std::string& text, int every) {
    std::istringstream in(text);
    std::string word, out;
    int on_line = 0;
    bool after_v = false;
    while (in >> word) {
        const bool keyword = is_keyword(word);
        if (keyword || after_v || (every > 0 && on_line == every)) {
            if (!out.empty()) out += '\n';
            on_line = 0;
        } else {
            out += ' ';
        }
        out += word;
        after_v = word == "v";
        if (!keyword) ++on_line;
    }
    return out + "\n";
}

void expect_same_scene(const Scene& a, const Scene& b) {
    EXPECT_EQ(a.camera.position, b.camera.position);
    EXPECT_EQ(a.camera.fov, b.camera.fov);
    EXPECT_EQ(a.image.width, b.image.width);
    EXPECT_EQ(a.render.background, b.render.background);
    ASSERT_EQ(a.lights.size(), b.lights.size());
    for (std::size_t i = 0; i < a.lights.size(); ++i) {
        EXPECT_EQ(std::get<PointLight>(a.lights[i]).position,
                  std::get<PointLight>(b.lights[i]).position);
    }
    ASSERT_EQ(a.materials.size(), b.materials.size());
    for (const auto& [name, m] : a.materials) {
        EXPECT_EQ(m.transparency, b.materials.at(name).transparency);
        EXPECT_EQ(m.reflectivity, b.materials.at(name).reflectivity);
    }
    ASSERT_EQ(a.objects.size(), b.objects.size());
    const auto sa = objects_of<Sphere>(a), sb = objects_of<Sphere>(b);
    ASSERT_EQ(sa.size(), sb.size());
    for (std::size_t i = 0; i < sa.size(); ++i) {
        EXPECT_EQ(sa[i].center, sb[i].center);
        EXPECT_EQ(sa[i].radius, sb[i].radius);
    }
    const auto pa = objects_of<Polygon>(a), pb = objects_of<Polygon>(b);
    ASSERT_EQ(pa.size(), pb.size());
    for (std::size_t i = 0; i < pa.size(); ++i)
        EXPECT_EQ(pa[i].vertices, pb[i].vertices);
    expect_same_meshes(a, b);
}

struct GeneratedScene {
    const char* name;
    std::string text;
    std::size_t spheres, polygons, mesh_triangles, lights;
};

TEST(NffReader, TheSpdGeneratorsOutputLoadsInAnyLineLayout) {
    // A cone or cylinder is 64 triangles (32 segments), a `p 3` or a `pp 3` one triangle.
    const GeneratedScene scenes[] = {
        {"rings", rings_like(), 10, 1, 10 * 64, 3}, {"tree", tree_like(), 2, 1, 3 * 64, 7},
        {"mount", mount_like(), 4, 0, 32, 1},       {"tetra", tetra_like(), 0, 0, 16, 1},
        {"teapot -t", patches_like(), 0, 0, 6, 2},
    };
    for (const GeneratedScene& g : scenes) {
        SCOPED_TRACE(g.name);
        const Scene s = parse_ok(g.text);
        EXPECT_EQ(objects_of<Sphere>(s).size(), g.spheres);
        EXPECT_EQ(objects_of<Polygon>(s).size(), g.polygons);
        std::size_t triangles = 0;
        for (const Mesh& m : objects_of<Mesh>(s))
            triangles += m.triangles.size();
        EXPECT_EQ(triangles, g.mesh_triangles);
        EXPECT_EQ(s.lights.size(), g.lights);
        EXPECT_EQ(s.image.width, 512);
        // Every layout of the same words reads as the same scene: an entity's numbers on its
        // own line, one word a line, and runs of 2, 3 and 5 numbers broken anywhere.
        for (const int every : {0, 1, 2, 3, 5}) {
            SCOPED_TRACE(every);
            const std::string text = relayout(g.text, every);
            expect_same_scene(s, parse_ok(text));
        }
        // And it renders under the SPD procedure (at a small size: only that it renders).
        Scene small = s;
        small.image = {24, 24};
        EXPECT_GT(render(World(spd_procedure(std::move(small)))).stats.camera_hits, 0u);
    }
}

// ---- the SPD files

TEST(NffReader, BallsHas7381SpheresAndAFloorPolygon) {
    const Scene s =
        parse_ok(testing::read_file(std::string(TESSERA_SCENES_DIR) + "/spd/balls.nff"));
    EXPECT_EQ(objects_of<Sphere>(s).size(), 7381u);
    EXPECT_EQ(objects_of<Polygon>(s).size(), 1u);
    EXPECT_EQ(s.objects.size(), 7382u);
    EXPECT_EQ(s.lights.size(), 3u);
    EXPECT_EQ(s.materials.size(), 2u);
    EXPECT_EQ(s.image.width, 512);
    EXPECT_EQ(s.image.height, 512);
    EXPECT_EQ(s.render.background, (Color{0.078, 0.361, 0.753}));
}

TEST(NffReader, TeapotHas9264PolygonsAndPatches) {
    const std::string text =
        testing::read_file(std::string(TESSERA_SCENES_DIR) + "/spd/teapot.nff");
    const Scene s = parse_ok(text);
    const auto polygons = objects_of<Polygon>(s);
    const auto meshes = objects_of<Mesh>(s);
    std::size_t patches = 0;
    for (const Mesh& m : meshes)
        patches += m.triangles.size();
    EXPECT_EQ(polygons.size(), 144u);  // the checker floor
    EXPECT_EQ(patches, 9120u);         // the teapot, one triangle a patch
    EXPECT_EQ(polygons.size() + patches, 9264u);
    EXPECT_EQ(meshes.size(), 1u);  // one material: one mesh
    EXPECT_EQ(s.lights.size(), 2u);
}

}  // namespace
}  // namespace tessera
