// Scene -> World: materials, mesh transforms, dropped triangles, the BVH over a million.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "scene/mesh_transform.h"
#include "tessera/error.h"
#include "tessera/render.h"
#include "tessera/world.h"
#include "trace/intersect.h"

namespace tessera::detail {
namespace {

TEST(World, DegenerateMeshTrianglesAreDroppedAndCounted) {
    Scene s;
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}};
    m.triangles = {{0, 1, 2}, {0, 1, 3}, {2, 2, 1}};  // the last two have no area
    s.objects.push_back(m);
    const World world(s);
    EXPECT_EQ(world.info().triangles, 1u);
    EXPECT_EQ(world.info().triangles_dropped, 2u);
    RenderOptions o;
    o.region = Region{0, 0, 4, 4};
    EXPECT_EQ(render(world, o).stats.triangles_dropped, 2u);
}

TEST(World, MeshTransformScalesThenRotatesThenTranslates) {
    MeshTransform t;
    t.scale = {2, 1, 1};
    t.rotate = {0, 90, 0};  // about y: +x goes to -z
    t.translate = {0, 0, 10};
    const Affine a(t);
    const Vec3 p = a.point({1, 0, 0});
    EXPECT_NEAR(p.x, 0, 1e-15);
    EXPECT_NEAR(p.y, 0, 1e-15);
    EXPECT_NEAR(p.z, 8, 1e-15);
    MeshTransform r;
    r.rotate = {90, 90, 0};  // x first: +y goes to +z; then y: +z goes to +x
    const Vec3 q = Affine(r).point({0, 1, 0});
    EXPECT_NEAR(q.x, 1, 1e-15);
    EXPECT_NEAR(q.y, 0, 1e-15);
    EXPECT_NEAR(q.z, 0, 1e-15);
}

TEST(World, NormalsFollowTheInverseTranspose) {
    MeshTransform t;
    t.scale = {1, 4, 1};
    const Affine a(t);
    // The surface x + y = 0 has normal (1, 1, 0); stretched in y it becomes x + y / 4 = 0.
    const Vec3 n = normalize(a.normal({1, 1, 0}));
    EXPECT_NEAR(n.x, 4 / std::sqrt(17.0), 1e-15);
    EXPECT_NEAR(n.y, 1 / std::sqrt(17.0), 1e-15);
}

TEST(World, MirroringTransformKeepsTheFrontOutside) {
    // One triangle, counter-clockwise seen from -z (front toward -z); mirrored in x, it must
    // still face -z, or refraction would swap inside and outside.
    for (double sx : {1.0, -1.0}) {
        Scene s;
        Mesh m;
        m.positions = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}};
        m.triangles = {{0, 1, 2}};
        m.transform.scale = {sx, 1, 1};
        s.objects.push_back(m);
        const World world(s);
        const Ray r{{0.2 * sx, 0.2, -1}, {0, 0, 1}};
        Hit hit;
        ASSERT_TRUE(closest_hit(world.data(), r, hit));
        EXPECT_LT(surface_at(world.data(), r, hit).normal.z, 0) << "scale x " << sx;
    }
}

TEST(World, MaterialsResolveByNameInlineOrDefault) {
    Scene s;
    Material red;
    red.color = {1, 0, 0};
    Material green;
    green.color = {0, 1, 0};
    s.materials["red"] = red;
    s.objects.push_back(Sphere{{0, 0, 0}, 1, std::string("red")});
    s.objects.push_back(Sphere{{0, 0, 5}, 1, green});
    s.objects.push_back(Sphere{{0, 0, 10}, 1});
    const World world(s);
    const auto color_at = [&](double z) {
        const Ray r{{0, 0, z - 3}, {0, 0, 1}};
        Hit hit;
        EXPECT_TRUE(closest_hit(world.data(), r, hit));
        return world.data().materials[surface_at(world.data(), r, hit).material].color;
    };
    EXPECT_EQ(color_at(0), (Color{1, 0, 0}));
    EXPECT_EQ(color_at(5), (Color{0, 1, 0}));
    EXPECT_EQ(color_at(10), (Color{1, 1, 1}));
}

TEST(World, RefusesAnInvalidScene) {
    Scene s;
    s.objects.push_back(Sphere{{0, 0, 0}, -1});
    EXPECT_THROW(World{s}, SceneException);
}

// A height field of 2 * n * n triangles with smooth normals.
Mesh terrain(int n) {
    Mesh m;
    for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
            const double x = -1 + 2.0 * i / n, z = -1 + 2.0 * j / n;
            const double h = 0.1 * std::sin(7 * x) * std::cos(5 * z);
            m.positions.push_back({x, h, z});
            m.normals.push_back(normalize(Vec3{-0.7 * std::cos(7 * x) * std::cos(5 * z), 1,
                                               0.5 * std::sin(7 * x) * std::sin(5 * z)}));
        }
    }
    const auto at = [n](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            m.triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j)});
            m.triangles.push_back({at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)});
        }
    }
    return m;
}

TEST(World, AMillionTriangleMeshLoadsAndRenders) {
    Scene s;
    s.image = {48, 48};
    s.camera = {{0, 4, 0}, {0, 0, 0}, {0, 0, 1}, 25};  // looking straight down at it
    s.objects.push_back(terrain(708));  // 1,002,528 triangles, as the POV-Ray mesh bench
    s.lights.push_back(PointLight{{-3, 4, -2}});
    const World world(s);
    EXPECT_EQ(world.info().triangles, 2u * 708 * 708);
    EXPECT_GT(world.data().triangle_blocks.size(), world.info().triangles / 4);
    const RenderResult r = render(world);
    EXPECT_EQ(r.stats.camera_hits, 48u * 48);  // the terrain fills the view
    EXPECT_GT(r.image.at(32, 24).x, 0);
}

}  // namespace
}  // namespace tessera::detail
