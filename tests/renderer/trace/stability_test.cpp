// The torture suite: for each place where the textbook method fails, a test that measures it
// failing (naive/naive_methods.h) and a test that shows Tessera's method holding over the
// whole range, with zero tolerance where zero is the right answer. The measurements are
// naive/stability_measures.h, shared with bench/stability, which runs them larger.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "naive/stability_measures.h"
#include "scene_files.h"
#include "trace/shading.h"

namespace tessera::testing {
namespace {

// ---- 1. A sphere far and small ----------------------------------------------------------

TEST(FarSphere, TextbookQuadraticLosesTheSphere) {
    const FarSphere near = far_sphere(10, 48);
    EXPECT_EQ(near.naive_pixels.failures, 0u);  // at 10 radii the textbook is fine
    const FarSphere far = far_sphere(1e8, 48);
    EXPECT_GT(far.naive_pixels.rate(), 0.1) << far.naive_pixels.failures;
    EXPECT_GT(far_sphere(1e6, 16).naive_grazing.rate(), 0.1);
    EXPECT_GT(far.naive_depth_error, 0.1);  // a tenth of a radius off the surface
}

TEST(FarSphere, OursHitsAndMissesExactlyAtEveryDistance) {
    for (double d = 10; d <= 1e9; d *= 10) {
        const FarSphere f = far_sphere(d, 48);
        EXPECT_EQ(f.tessera_pixels.failures, 0u) << "distance " << d;
        EXPECT_EQ(f.tessera_grazing.failures, 0u) << "distance " << d;  // 1e-5 r from tangent
        EXPECT_LT(f.tessera_t_error, 2e-14) << "distance " << d;        // docs/stability.md, mode 1
        EXPECT_GT(f.tessera_pixels.trials, 2000u);
    }
}

// Found by this suite: the triangle blocks are single precision relative to their object's
// anchor, and a ray origin far from the anchor rounded to float lost the whole mesh from 1e5
// sizes away. The origin is now moved along the ray toward the object first (origin_shift).
TEST(FarMesh, HitsAndMissesExactlyAtEveryDistance) {
    for (double d = 10; d <= 1e9; d *= 10) {
        const FarMesh f = far_mesh(d, 2, 40);
        EXPECT_EQ(f.tessera_pixels.failures, 0u) << "distance " << d;
        EXPECT_EQ(f.naive_pixels.failures, 0u) << "distance " << d;  // double holds here
    }
}

// ---- 2. Rays leaving a surface, at every scale ------------------------------------------

Scene small_whitted() {
    Scene s = example_scene("whitted");
    s.image = {96, 72};
    return s;
}

TEST(Offsets, TheHarnessWithOurOffsetsDrawsTheRenderersImage) {
    // The fixed-epsilon side is a copy of the shading model with another offset policy; with
    // Tessera's own policy (and its shadow rays lifted off smooth triangles, as the renderer
    // does) the copy must give render()'s very bits, or the comparison would measure the copy.
    const Scene s = small_whitted();
    const World world(s);
    EXPECT_TRUE(OffsetTracer(world.data(), tessera_offsets(), true).render() == render_image(s));
    // Without the lift the dome's terminator differs: the copy does see the smooth mesh.
    EXPECT_FALSE(OffsetTracer(world.data(), tessera_offsets(), false).render() == render_image(s));
}

TEST(Offsets, EveryFixedEpsilonFailsAtSomeScale) {
    const ScaleReference ref = scale_reference(small_whitted(), 1);
    const std::vector<double> epsilons{1e-2, 1e-4, 1e-6, 1e-9};
    std::vector<double> worst(epsilons.size(), 0);
    for (const auto& [scale, translation] :
         std::vector<std::pair<double, double>>{{1e-4, 0}, {1e5, 1e4}}) {
        const ScaleCase c = scale_case(ref, scale, translation, epsilons, 1);
        for (std::size_t i = 0; i < epsilons.size(); ++i)
            worst[i] = std::max(worst[i], c.naive[i].rate());
    }
    for (std::size_t i = 0; i < epsilons.size(); ++i)
        EXPECT_GT(worst[i], 0.001) << "epsilon " << epsilons[i];
}

TEST(Offsets, OursAgreeWithTheUnitScaleImageAtEveryScale) {
    // docs/stability.md, mode 2: at 160x120, no pixel off by more than 2/255 at any scale.
    Scene whitted = example_scene("whitted");
    whitted.image = {160, 120};
    const ScaleReference ref = scale_reference(whitted, 2);
    for (double translation : {0.0, 1e2, 1e4}) {
        for (double scale = 1e-4; scale <= 1.01e5; scale *= 10) {
            const ScaleCase c = scale_case(ref, scale, translation, {}, 2);
            EXPECT_EQ(c.tessera.failures, 0u) << "scale " << scale << " moved " << translation
                                              << " sizes: " << c.tessera.failures << " pixels";
            EXPECT_EQ(c.tessera.trials, 160u * 120);
            EXPECT_EQ(c.tessera_nonfinite.failures, 0u);
        }
    }
}

TEST(Offsets, ScaledSceneHelperKeepsTheCheckerUnderTranslation) {
    // The helper moves the scene by whole pairs of checker cubes, with n * cell / cell == n.
    for (double cell : {1e-4, 0.1, 1.0, 1e5}) {
        const Vec3 t = checker_safe_translation(1e4 * 10 * cell, cell);
        const double n = t.x / cell;
        EXPECT_EQ(n, std::round(n));
        EXPECT_EQ(std::fmod(n, 2.0), 0.0);
        EXPECT_GE(t.x, 1e5 * cell);
    }
}

// ---- 3. Watertight meshes -----------------------------------------------------------------

TEST(Watertight, MollerTrumboreLeaksThroughEdgesAndVertices) {
    const LeakCase c = leak_case(4, 0, 20000, 0, 11);
    EXPECT_GT(c.naive_double.rate(), 0.01) << c.naive_double.failures;
    EXPECT_GT(c.naive_float.rate(), 0.01) << c.naive_float.failures;
}

TEST(Watertight, TheTrianglesAroundThePointAreAllThatMatter) {
    // The naive side asks only the triangles around the edge or vertex aimed at; asking all
    // of them finds the very same leaks (the mesh is convex: the ray leaves it once).
    const LeakCase local = leak_case(2, 0, 3000, 0, 5);
    const LeakCase all = leak_case(2, 0, 3000, 0, 5, true);
    EXPECT_EQ(local.naive_double.failures, all.naive_double.failures);
    EXPECT_EQ(local.naive_float.failures, all.naive_float.failures);
    EXPECT_GT(all.naive_double.failures, 0u);
}

TEST(Watertight, OursNeverLeaksNearOrFarFromTheOrigin) {
    for (double translation : {0.0, 1e3, 1e6}) {
        const LeakCase c = leak_case(5, translation, 40000, 64, 3);
        EXPECT_EQ(c.tessera.failures, 0u) << "moved " << translation;
        EXPECT_EQ(c.tessera.trials, 40000u);
        EXPECT_EQ(c.tessera_image.failures, 0u) << "moved " << translation;
        EXPECT_EQ(c.triangles, 20480u);
    }
}

// ---- 4. The tutorial's r + s + t == 1.0 ---------------------------------------------------

TEST(Barycentric, TutorialEqualityRejectsTrueHits) {
    const BarycentricCase c = barycentric_case(1, 5000, 1);
    EXPECT_GT(c.tutorial_missed.rate(), 0.1) << c.tutorial_missed.failures;
    EXPECT_EQ(c.tutorial_false.failures, 0u);
}

TEST(Barycentric, OursTakesEveryTrueHitAndNoMissAtEveryScale) {
    for (double scale = 1e-4; scale <= 1.01e4; scale *= 100) {
        const BarycentricCase c = barycentric_case(scale, 2000, 2);
        EXPECT_EQ(c.tessera_missed.failures, 0u) << "scale " << scale;
        EXPECT_EQ(c.tessera_false.failures, 0u) << "scale " << scale;
        EXPECT_GT(c.tessera_missed.trials, 1900u);
    }
}

// ---- 5. Degenerate input ------------------------------------------------------------------

TEST(Degenerate, TortureScenesRenderWithoutNaN) {
    for (const TortureScene& t : torture_scenes(24)) {
        Image image;
        ASSERT_NO_THROW(image = render_image(t.scene)) << t.name;
        EXPECT_EQ(nonfinite_pixels(image).failures, 0u) << t.name;
    }
}

TEST(Degenerate, EveryNumberPoisonedWithNaNOrInfinityIsRefused) {
    const Count accepted = poisoned_numbers_accepted(everything_scene(example_scene("whitted")));
    EXPECT_EQ(accepted.failures, 0u);
    EXPECT_GT(accepted.trials, 3u * 150);  // every number of the scene, three ways
}

TEST(Degenerate, ZeroRadiusAndCollinearPolygonsAreRefused) {
    Scene s;
    s.objects.push_back(Sphere{{0, 0, 0}, 0});
    EXPECT_TRUE(validate(s).has_value());
    s.objects[0] = Polygon{{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}};
    EXPECT_TRUE(validate(s).has_value());
    s.objects[0] = Triangle{{Vec3{0, 0, 0}, Vec3{1, 1, 1}, Vec3{2, 2, 2}}};
    EXPECT_TRUE(validate(s).has_value());
}

TEST(Degenerate, TextbookMethodsLoseHugeAndTinyPrimitives) {
    // The quadratic squares the distance and the radius: beyond 1e154 it overflows, below
    // 1e-154 it underflows. Moller-Trumbore's t is a product of three lengths divided by one
    // of two: beyond about 1e102 (below 1e-102) that product over- (under-) flows.
    // Every true hit is lost (half the rays; the true misses are missed by default).
    for (double size : {1e-200, 1e200}) {
        const SizeCase c = size_case(size, 20);
        EXPECT_EQ(c.naive_sphere.failures, c.naive_sphere.trials / 2) << "size " << size;
    }
    for (double size : {1e-130, 1e130}) {
        const SizeCase c = size_case(size, 20);
        EXPECT_EQ(c.naive_triangle.failures, c.naive_triangle.trials / 2) << "size " << size;
    }
}

TEST(Degenerate, SpheresOfAnySizeAndTrianglesTo1e150) {
    // Every known hit hit, every known miss missed, every t finite: spheres from 1e-300 to
    // 1e300 (solved in units of a power of two near their size), triangles from 1e-150 to
    // 1e150 (blocks in units of a power of two near their object's size; the cross product of
    // two edges, their normal, overflows beyond). Found by this suite: the triangle blocks'
    // products of three lengths left float's range below 1e-14 and above 1e12, and the
    // normal's squared length dropped every triangle beyond 1e77 as degenerate.
    for (double e = -300; e <= 300; e += 25) {
        const SizeCase c = size_case(std::pow(10.0, e), 50);
        EXPECT_EQ(c.tessera_sphere.failures, 0u) << "size 1e" << e;
        EXPECT_EQ(c.tessera_sphere.trials, 100u);
        if (std::fabs(e) <= 150) {
            EXPECT_EQ(c.tessera_triangle.failures, 0u) << "size 1e" << e;
            EXPECT_EQ(c.tessera_triangle.trials, 100u);
        }
    }
}

TEST(Degenerate, CriticalAngleSweepStaysFinite) {
    // Ten thousand rays inside glass within 1e-7 degrees of the critical angle, refracted
    // (k just above 0) or totally reflected (just below): never a NaN.
    Scene s;
    Material glass;
    glass.diffuse = 0;
    glass.transparency = 0.9;
    glass.reflectivity = 0.1;
    glass.ior = 1.5;
    s.ambient = {1, 1, 1};
    s.render.background = {0, 0, 1};
    s.objects.push_back(Plane{{0, 0, 0}, {0, 1, 0}, glass});
    const World world(s);
    RenderStats stats;
    detail::Tracer tracer(world.data(), stats);
    const double critical = std::asin(1 / 1.5);
    int refracted = 0;
    for (int i = -5000; i <= 5000; ++i) {
        const double a = critical + i * 1e-7 * std::numbers::pi / 180 / 5000;
        const std::uint64_t before = stats.refraction_rays;
        const Color c = tracer.trace_camera({{0, -1, 0}, {std::sin(a), std::cos(a), 0}}, 7);
        EXPECT_TRUE(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z)) << i;
        refracted += stats.refraction_rays > before;
    }
    EXPECT_GT(refracted, 1000);  // both sides of the angle are exercised
    EXPECT_LT(refracted, 9000);
}

}  // namespace
}  // namespace tessera::testing
