// The shadow terminator fix (terminator.h): the lifted point against the geometry it
// stands for, and the artefact it removes, measured on low-poly spheres.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "naive/stability_measures.h"
#include "trace/terminator.h"

namespace tessera::detail {
namespace {

using Tri = std::array<Vec3, 3>;
constexpr Vec3 kNoError{0, 0, 0};

Vec3 at(const Tri& v, const std::array<double, 3>& b) {
    return b[0] * v[0] + b[1] * v[1] + b[2] * v[2];
}

TEST(Terminator, FlatTriangleIsNotLifted) {
    const Tri v{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}};
    const Tri n{Vec3{0, 0, 1}, Vec3{0, 0, 1}, Vec3{0, 0, 1}};
    const std::array<double, 3> b{0.2, 0.3, 0.5};
    const Vec3 p = at(v, b);
    const LiftedPoint l = terminator_point(v, n, b, p, kNoError);
    EXPECT_EQ(l.point, p);
}

// A triangle of an icosahedron inscribed in the unit sphere, with the sphere's normals.
Tri sphere_triangle() {
    const double g = (1 + std::sqrt(5.0)) / 2;
    return {normalize(Vec3{0, 1, g}), normalize(Vec3{-1, g, 0}), normalize(Vec3{1, g, 0})};
}

TEST(Terminator, PointOnASphereTriangleRisesTowardTheSphere) {
    const Tri v = sphere_triangle();
    const Tri& n = v;  // on the unit sphere the normal is the position
    for (const std::array<double, 3>& b : {std::array<double, 3>{1.0 / 3, 1.0 / 3, 1.0 / 3},
                                           {0.6, 0.3, 0.1},
                                           {0.05, 0.05, 0.9},
                                           {0.5, 0.5, 0}}) {
        const Vec3 p = at(v, b);
        const LiftedPoint l = terminator_point(v, n, b, p, kNoError);
        // Outward of the flat triangle, by much of the distance to the sphere (the sagitta
        // 1 - |p|), and never beyond the sphere by more than that distance: the smooth
        // surface of the vertex normals bulges a little past the sphere on coarse triangles.
        const double sagitta = 1 - length(p);
        const Vec3 outward = normalize(p);
        EXPECT_GT(dot(l.point - p, outward), 0.3 * sagitta);
        EXPECT_LT(length(l.point) - 1, sagitta);
    }
}

TEST(Terminator, VerticesStayPut) {
    const Tri v = sphere_triangle();
    for (int k = 0; k < 3; ++k) {
        std::array<double, 3> b{0, 0, 0};
        b[k] = 1;
        EXPECT_EQ(terminator_point(v, v, b, v[k], kNoError).point, v[k]) << k;
    }
}

TEST(Terminator, ConcaveSideIsNotLifted) {
    // Seen from inside the sphere (normals toward the centre) the flat point is already on
    // the viewer's side of the smooth surface.
    const Tri v = sphere_triangle();
    const Tri inward{-v[0], -v[1], -v[2]};
    const std::array<double, 3> b{0.2, 0.5, 0.3};
    const Vec3 p = at(v, b);
    EXPECT_EQ(terminator_point(v, inward, b, p, kNoError).point, p);
}

TEST(Terminator, ErrorBoundCoversThePointsOwn) {
    const Tri v = sphere_triangle();
    const std::array<double, 3> b{0.3, 0.3, 0.4};
    const Vec3 e{1e-12, 2e-12, 3e-12};
    const LiftedPoint l = terminator_point(v, v, b, at(v, b), e);
    for (int i = 0; i < 3; ++i)
        EXPECT_GE(l.error[i], e[i]);
}

TEST(Terminator, ShadowSurfaceOfASmoothTriangleIsLifted) {
    Scene s;
    s.objects.push_back(testing::icosphere(1));
    const World world(s);
    const Ray r{{0.05, 0.1, -3}, {0, 0, 1}};
    Hit hit;
    ASSERT_TRUE(closest_hit(world.data(), r, hit));
    const Surface surface = surface_at(world.data(), r, hit);
    const Surface from = shadow_surface(world.data(), surface, -r.dir);
    const double sagitta = 1 - length(surface.point);
    EXPECT_GT(length(from.point) - length(surface.point), 0.3 * sagitta);
    EXPECT_LT(length(from.point) - 1, sagitta);
    EXPECT_EQ(from.normal, surface.normal);  // only the point moves
    EXPECT_EQ(from.shading_normal, surface.shading_normal);
    // Seen from inside, nothing lifts: the flat point is on the viewer's side already.
    EXPECT_EQ(shadow_surface(world.data(), surface, r.dir).point, surface.point);
    // Flat-shaded triangles and spheres have nothing to lift.
    Scene flat;
    Mesh m = testing::icosphere(1);
    m.normals.clear();
    flat.objects.push_back(m);
    flat.objects.push_back(Sphere{{0, 0, 5}, 1});
    const World flat_world(flat);
    for (const Ray& ray : {r, Ray{{0.1, 0, 2}, {0, 0, 1}}}) {
        ASSERT_TRUE(closest_hit(flat_world.data(), ray, hit));
        const Surface plain = surface_at(flat_world.data(), ray, hit);
        EXPECT_EQ(shadow_surface(flat_world.data(), plain, -ray.dir).point, plain.point);
        EXPECT_EQ(shadow_surface(flat_world.data(), plain, -ray.dir).error, plain.error);
    }
}

TEST(Terminator, FlatShadowOriginsShowTheArtefact) {
    for (int levels : {0, 1, 2, 3}) {
        const testing::TerminatorCase c = testing::terminator_case(levels, 48);
        EXPECT_GT(c.flat.rate(), 0.001) << c.triangles << " triangles";
    }
}

TEST(Terminator, LiftedShadowOriginsRemoveIt) {
    for (int levels : {0, 1, 2, 3, 4}) {
        const testing::TerminatorCase c = testing::terminator_case(levels, 48);
        EXPECT_EQ(c.smooth.failures, 0u) << c.triangles << " triangles";
        EXPECT_GT(c.smooth.trials, 3000u);
    }
}

// The same shading model with shadow rays from the flat triangles draws the artefact...
TEST(Terminator, FlatShadowOriginsDrawTheArtefact) {
    for (int levels : {0, 1, 2}) {
        const testing::Count c = testing::rendered_terminator_artefacts(levels, 64, true);
        EXPECT_GT(c.rate(), 0.01) << levels << ": " << c.failures << " of " << c.trials;
    }
}

// ...and Tracer::direct(), which starts them from shadow_surface() (terminator.h), draws
// none, on the coarsest sphere as on finer ones.
TEST(Terminator, RendererDrawsNoTerminatorArtefact) {
    for (int levels : {0, 1, 2, 3}) {
        const testing::Count c = testing::rendered_terminator_artefacts(levels, 64);
        EXPECT_EQ(c.failures, 0u) << levels;
        EXPECT_GT(c.trials, 500u);
    }
}

}  // namespace
}  // namespace tessera::detail
