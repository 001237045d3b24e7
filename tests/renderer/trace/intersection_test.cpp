// Ray-primitive tests: hits, misses by a hair, edges and vertices, parallel rays, rays that
// start on a surface or inside it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tessera/world.h"
#include "trace/intersect.h"
#include "world/plane_shape.h"
#include "world/polygon_shape.h"
#include "world/sphere_shape.h"
#include "world/triangle4.h"

namespace tessera::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Ray ray_to(const Vec3& origin, const Vec3& target) {
    return {origin, normalize(target - origin)};
}

struct TriangleShape {
    Vec3 p0, p1, p2;
};
struct TriangleHit {
    double t = 0, b0 = 0, b1 = 0, b2 = 0;
};

// The triangle alone in lane 0 of a block anchored at the origin, as the world stores it.
bool hits_triangle(const TriangleShape& tri, const Ray& r, TriangleHit* out = nullptr) {
    Triangle4 block{};
    const Vec3* v[3] = {&tri.p0, &tri.p1, &tri.p2};
    for (int k = 0; k < 3; ++k) {
        for (int a = 0; a < 3; ++a)
            block.v[k][a][0] = static_cast<float>((*v[k])[a]);
    }
    float o[3], t[4], b1[4], b2[4];
    local_origin(r.origin, {0, 0, 0}, 1.0, o);
    const bool hit = intersect4(block, o, ShearRay(r.dir), INFINITY, t, b1, b2) & 1;
    if (out && hit) *out = {t[0], 1.0 - b1[0] - b2[0], b1[0], b2[0]};
    return hit;
}

TEST(Intersection, SphereFromOutsideGivesBothRoots) {
    double t0, t1;
    ASSERT_TRUE(sphere_roots({{0, 0, 0}, 1}, {0, 0, -5}, {0, 0, 1}, t0, t1));
    EXPECT_DOUBLE_EQ(t0, 4);
    EXPECT_DOUBLE_EQ(t1, 6);
}

TEST(Intersection, SphereFromInsideHasOneRootAhead) {
    double t0, t1;
    ASSERT_TRUE(sphere_roots({{1, 2, 3}, 2}, {1, 2, 3}, {0, 1, 0}, t0, t1));
    EXPECT_DOUBLE_EQ(t0, -2);
    EXPECT_DOUBLE_EQ(t1, 2);
}

TEST(Intersection, SphereMissedByAHair) {
    double t0, t1;
    const SphereShape s{{0, 0, 0}, 1};
    // A ray parallel to z at x = 1 + 1e-12 passes outside; at 1 - 1e-12 it cuts the sphere.
    EXPECT_FALSE(sphere_roots(s, {1 + 1e-12, 0, -5}, {0, 0, 1}, t0, t1));
    ASSERT_TRUE(sphere_roots(s, {1 - 1e-12, 0, -5}, {0, 0, 1}, t0, t1));
    EXPECT_NEAR(t0, 5, 1e-5);
    EXPECT_NEAR(t1, 5, 1e-5);
}

TEST(Intersection, SphereFarAndSmallKeepsItsDigits) {
    // A unit sphere 1e9 away: the textbook discriminant would be rounding noise here.
    double t0, t1;
    ASSERT_TRUE(sphere_roots({{0, 0, 1e9}, 1}, {0, 0.5, 0}, {0, 0, 1}, t0, t1));
    const double half_chord = std::sqrt(1 - 0.25);
    EXPECT_NEAR(t0, 1e9 - half_chord, 1e-6);
    EXPECT_NEAR(t1, 1e9 + half_chord, 1e-6);
    EXPECT_FALSE(sphere_roots({{0, 0, 1e9}, 1}, {0, 1.0000001, 0}, {0, 0, 1}, t0, t1));
}

TEST(Intersection, PlaneParallelRayMisses) {
    double t;
    const PlaneShape p{{0, 0, 0}, {0, 1, 0}};
    EXPECT_FALSE(plane_hit(p, {0, 1, 0}, {1, 0, 0}, t));
    EXPECT_FALSE(plane_hit(p, {0, 0, 0}, {0, 0, 1}, t));  // lying in the plane
    ASSERT_TRUE(plane_hit(p, {0, 2, 0}, {0, -1, 0}, t));
    EXPECT_DOUBLE_EQ(t, 2);
}

TEST(Intersection, PlaneBehindTheOriginOrUnderItIsMissed) {
    double t;
    const PlaneShape p{{0, 0, 0}, {0, 1, 0}};
    EXPECT_FALSE(plane_hit(p, {0, 2, 0}, {0, 1, 0}, t));    // above it, going up
    EXPECT_FALSE(plane_hit(p, {0, -2, 0}, {0, -1, 0}, t));  // below it, going down
    EXPECT_FALSE(plane_hit(p, {0, 0, 0}, {0, 1, 0}, t));    // starting on it
    ASSERT_TRUE(plane_hit(p, {0, -2, 0}, {0, 0.5, 0}, t));  // from below, both signs negative
    EXPECT_DOUBLE_EQ(t, 4);
}

TEST(Intersection, SnapToPlaneIsExactForAxisAlignedPlanes) {
    const Vec3 p = snap_to_plane({0.3, 1e-17, -7.25}, {0, 0, 0}, {0, 1, 0});
    EXPECT_EQ(p.y, 0.0);
    EXPECT_EQ(p.x, 0.3);
    EXPECT_EQ(p.z, -7.25);
}

TEST(Intersection, TriangleInteriorHitHasBarycentrics) {
    const TriangleShape tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    TriangleHit h;
    ASSERT_TRUE(hits_triangle(tri, {{0.25, 0.5, -2}, {0, 0, 1}}, &h));
    EXPECT_DOUBLE_EQ(h.t, 2);
    EXPECT_NEAR(h.b0, 0.25, 1e-7);  // single precision, as the blocks are
    EXPECT_NEAR(h.b1, 0.25, 1e-7);
    EXPECT_NEAR(h.b2, 0.5, 1e-7);
}

TEST(Intersection, TriangleHitFromEitherSide) {
    const TriangleShape tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    EXPECT_TRUE(hits_triangle(tri, {{0.2, 0.2, -1}, {0, 0, 1}}));
    EXPECT_TRUE(hits_triangle(tri, {{0.2, 0.2, 1}, {0, 0, -1}}));
}

TEST(Intersection, TriangleMissedByAHair) {
    // A hair: one float ulp, the blocks' precision (6e-8 at 0.5; far finer next to 0).
    const TriangleShape tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    EXPECT_FALSE(hits_triangle(tri, {{-1e-30, 0.5, -1}, {0, 0, 1}}));
    EXPECT_TRUE(hits_triangle(tri, {{1e-30, 0.5, -1}, {0, 0, 1}}));
    const double hair = std::nextafter(0.5f, 1.0f) - 0.5;
    EXPECT_FALSE(hits_triangle(tri, {{0.5 + hair, 0.5, -1}, {0, 0, 1}}));
    EXPECT_TRUE(hits_triangle(tri, {{0.5 - hair, 0.5, -1}, {0, 0, 1}}));
}

TEST(Intersection, TriangleParallelRayMisses) {
    const TriangleShape tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    EXPECT_FALSE(hits_triangle(tri, {{-1, 0.2, 0}, {1, 0, 0}}));
    EXPECT_FALSE(hits_triangle(tri, {{-1, 0.2, 1e-30}, {1, 0, 0}}));
}

TEST(Intersection, TriangleBehindTheRayIsNotHit) {
    const TriangleShape tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    EXPECT_FALSE(hits_triangle(tri, {{0.2, 0.2, 1}, {0, 0, 1}}));
}

TEST(Intersection, SharedEdgeAndVertexAreWatertight) {
    // Two triangles sharing the edge (0,0,0)-(1,1,0), and a fan of four around (0,0,0).
    const TriangleShape a{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
    const TriangleShape b{{0, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    for (double s : {0.0, 1e-30, 0.1, 0.3, 0.5, 0.7, 0.999999}) {
        const Ray r{{s, s, -1}, {0, 0, 1}};
        EXPECT_TRUE(hits_triangle(a, r) || hits_triangle(b, r)) << "edge point " << s;
    }
    const TriangleShape fan[4] = {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}},
                                  {{0, 0, 0}, {0, 1, 0}, {-1, 0, 0}},
                                  {{0, 0, 0}, {-1, 0, 0}, {0, -1, 0}},
                                  {{0, 0, 0}, {0, -1, 0}, {1, 0, 0}}};
    // Rays through the shared vertex from many directions.
    for (int i = 0; i < 100; ++i) {
        const double a0 = i * 0.0628;
        const Ray r = ray_to({std::cos(a0), std::sin(a0), -3}, {0, 0, 0});
        int hits = 0;
        for (const auto& t : fan)
            hits += hits_triangle(t, r);
        EXPECT_GE(hits, 1) << "direction " << i;
    }
}

TEST(Intersection, RayStartingOnATriangleDoesNotHitIt) {
    const TriangleShape tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    // Leaving the surface at a grazing angle, from a point exactly on it.
    EXPECT_FALSE(hits_triangle(tri, {{0.3, 0.3, 0}, normalize(Vec3{1, 0, 1e-3})}));
    EXPECT_FALSE(hits_triangle(tri, {{0.3, 0.3, 0}, normalize(Vec3{0, 1, -1e-3})}));
}

TEST(Intersection, ConcavePolygonNotch) {
    // An arrow-shaped (concave) polygon: the notch at x in (0.5, 1), y near 0.5 is outside.
    const Point2D p[] = {{0, 0}, {1, 0}, {0.5, 0.5}, {1, 1}, {0, 1}};
    EXPECT_TRUE(point_in_polygon(p, 5, 0.25, 0.5));
    EXPECT_FALSE(point_in_polygon(p, 5, 0.9, 0.5));
    EXPECT_TRUE(point_in_polygon(p, 5, 0.9, 0.05));
    EXPECT_TRUE(point_in_polygon(p, 5, 0.9, 0.95));
    EXPECT_FALSE(point_in_polygon(p, 5, -0.01, 0.5));
    EXPECT_FALSE(point_in_polygon(p, 5, 0.5, 1.01));
}

TEST(Intersection, PolygonVertexOnTheTestLineCountsOnce) {
    // A diamond whose left and right vertices lie exactly on the line v = 0.
    const Point2D p[] = {{0, -1}, {1, 0}, {0, 1}, {-1, 0}};
    EXPECT_TRUE(point_in_polygon(p, 4, 0, 0));
    EXPECT_FALSE(point_in_polygon(p, 4, -2, 0));
    EXPECT_FALSE(point_in_polygon(p, 4, 2, 0));
}

Color shadow(const World& world, const Ray& r, double tmax) {
    BlockerHint hint;
    return transmittance(world.data(), r, tmax, hint);
}

Scene one_object_scene(Object o) {
    Scene s;
    s.objects.push_back(std::move(o));
    return s;
}

TEST(Intersection, WorldFindsTheClosestOfSeveral) {
    Scene s;
    s.objects.push_back(Sphere{{0, 0, 10}, 1});
    s.objects.push_back(Sphere{{0, 0, 5}, 1});
    s.objects.push_back(Plane{{0, 0, 20}, {0, 0, -1}});
    s.objects.push_back(Triangle{{Vec3{-1, -1, 3}, Vec3{1, -1, 3}, Vec3{0, 1, 3}}});
    const World world(s);
    Hit hit;
    ASSERT_TRUE(closest_hit(world.data(), {{0, 0, 0}, {0, 0, 1}}, hit));
    EXPECT_DOUBLE_EQ(hit.t, 3);
    ASSERT_TRUE(closest_hit(world.data(), {{0, 0.9, 3.5}, {0, 0, 1}}, hit));
    EXPECT_NEAR(hit.t, 5 - std::sqrt(1 - 0.81) - 3.5, 1e-12);
    ASSERT_TRUE(closest_hit(world.data(), {{5, 0, 0}, {0, 0, 1}}, hit));
    EXPECT_EQ(hit.prim.kind(), PrimKind::plane);
    EXPECT_DOUBLE_EQ(hit.t, 20);
    EXPECT_FALSE(closest_hit(world.data(), {{5, 0, 0}, {0, 0, -1}}, hit));
}

TEST(Intersection, SecondaryRaysLeaveTheSurfaceTheyStartOn) {
    // From a hit on a sphere far from the origin, a ray out must not find the sphere again,
    // and a ray in must find its far side, not its near one.
    for (double offset : {0.0, 1e3, 1e6}) {
        const Vec3 c{offset, offset, offset};
        const World world(one_object_scene(Sphere{c, 1}));
        const Ray camera{c + Vec3{0.3, 0.2, -5}, {0, 0, 1}};
        Hit hit;
        ASSERT_TRUE(closest_hit(world.data(), camera, hit));
        const Surface s = surface_at(world.data(), camera, hit);
        const Vec3 out = normalize(s.normal + Vec3{0.9, 0, 0});
        EXPECT_FALSE(closest_hit(world.data(), {offset_origin(s, out), out}, hit)) << offset;
        const Vec3 in = -s.normal;
        ASSERT_TRUE(closest_hit(world.data(), {offset_origin(s, in), in}, hit)) << offset;
        EXPECT_NEAR(hit.t, 2, 1e-9 * (1 + offset)) << offset;
    }
}

TEST(Intersection, PolygonHitThroughTheWorld) {
    const World world(one_object_scene(
        tessera::Polygon{{{0, 0, 2}, {2, 0, 2}, {1, 1, 2}, {2, 2, 2}, {0, 2, 2}}}));
    Hit hit;
    EXPECT_TRUE(closest_hit(world.data(), {{0.5, 1, 0}, {0, 0, 1}}, hit));
    EXPECT_DOUBLE_EQ(hit.t, 2);
    EXPECT_FALSE(closest_hit(world.data(), {{1.8, 1, 0}, {0, 0, 1}}, hit));  // in the notch
    EXPECT_FALSE(closest_hit(world.data(), {{0.5, 1, 3}, {0, 0, 1}}, hit));  // behind
    EXPECT_FALSE(closest_hit(world.data(), {{0.5, 1, 2}, {1, 0, 0}}, hit));  // in its plane
}

TEST(Intersection, TransmittanceMultipliesEachCrossing) {
    Scene s;
    Material glass;
    glass.transparency = 0.5;
    glass.color = {1, 0.5, 1};
    s.objects.push_back(Sphere{{0, 0, 5}, 1, glass});
    s.objects.push_back(tessera::Polygon{{{-1, -1, 8}, {1, -1, 8}, {1, 1, 8}, {-1, 1, 8}}, glass});
    const World world(s);
    const Ray r{{0, 0, 0}, {0, 0, 1}};
    const Color through_sphere = shadow(world, r, 7);
    EXPECT_DOUBLE_EQ(through_sphere.x, 0.25);
    EXPECT_DOUBLE_EQ(through_sphere.y, 0.0625);
    const Color through_both = shadow(world, r, 10);
    EXPECT_DOUBLE_EQ(through_both.x, 0.125);
    EXPECT_DOUBLE_EQ(shadow(world, r, 3.9).x, 1.0);

    Scene opaque;
    opaque.objects.push_back(Sphere{{0, 0, 5}, 1});
    EXPECT_EQ(shadow(World(opaque), r, 10), (Color{0, 0, 0}));
}

TEST(Intersection, TransmittanceCountsASharedEdgeOnce) {
    Material glass;
    glass.transparency = 0.5;
    Mesh quad;
    quad.positions = {{-1, -1, 2}, {1, -1, 2}, {1, 1, 2}, {-1, 1, 2}};
    quad.triangles = {{0, 1, 2}, {0, 2, 3}};
    quad.material = glass;
    const World world(one_object_scene(quad));
    // Along the diagonal both triangles report the crossing.
    EXPECT_DOUBLE_EQ(shadow(world, {{0, 0, 0}, {0, 0, 1}}, 5).x, 0.5);
    EXPECT_DOUBLE_EQ(shadow(world, {{0.5, -0.5, 0}, {0, 0, 1}}, 5).x, 0.5);
}

TEST(Intersection, OccludedAgreesWithTransmittanceForOpaqueScenes) {
    Scene s;
    s.objects.push_back(Sphere{{0, 0, 5}, 1});
    s.objects.push_back(Plane{{0, -2, 0}, {0, 1, 0}});
    s.objects.push_back(Triangle{{Vec3{2, -1, 4}, Vec3{4, -1, 4}, Vec3{3, 1, 4}}});
    const World world(s);
    for (double x = -1; x <= 5; x += 0.25) {
        for (double y : {-3.0, 0.0, 0.5}) {
            const Ray r{{0, 0, 0}, normalize(Vec3{x, y, 5})};
            for (double tmax : {2.0, 6.0, 100.0}) {
                EXPECT_EQ(occluded(world.data(), r, tmax), shadow(world, r, tmax).x == 0)
                    << x << " " << y << " " << tmax;
            }
        }
    }
}

TEST(Intersection, PacketsGiveEachRayItsOwnAnswer) {
    // A mesh, spheres, a polygon and a plane; camera-like packets (shared origin), packets
    // of spread origins, and incoherent ones (mixed direction signs: the fallback).
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    Scene s;
    Mesh m;
    for (int j = 0; j <= 20; ++j) {
        for (int i = 0; i <= 20; ++i)
            m.positions.push_back({i * 0.2 - 2, 0.3 * std::sin(i + j), j * 0.2});
    }
    for (std::uint32_t j = 0; j < 20; ++j) {
        for (std::uint32_t i = 0; i < 20; ++i) {
            const std::uint32_t a = j * 21 + i;
            m.triangles.push_back({a, a + 1, a + 22});
            m.triangles.push_back({a, a + 22, a + 21});
        }
    }
    s.objects.push_back(m);
    s.objects.push_back(Sphere{{0.5, 0.5, 2}, 0.4});
    s.objects.push_back(Plane{{0, -1, 0}, {0, 1, 0}});
    s.objects.push_back(tessera::Polygon{{{-1, 0, 3}, {1, 0, 3}, {1, 1, 3}, {-1, 1, 3}}});
    const World world(s);
    ASSERT_TRUE(packets_pay(world.data().bvh));  // else every packet goes ray by ray
    int hits = 0, blocked = 0;
    for (int packet = 0; packet < 300; ++packet) {
        Ray rays[kPacketSize];
        double tmax[kPacketSize];
        const Vec3 eye{u(rng), 2 + u(rng), -3};
        const Vec3 aim = normalize(Vec3{u(rng) * 0.3, -0.4, 1});
        for (int i = 0; i < kPacketSize; ++i) {
            const Vec3 origin = packet % 3 == 1 ? eye + Vec3{u(rng), u(rng), u(rng)} * 0.1 : eye;
            const Vec3 dir = packet % 3 == 2 ? normalize(Vec3{u(rng), u(rng), u(rng)})
                                             : normalize(aim + Vec3{u(rng), u(rng), 0} * 0.05);
            rays[i] = {origin, dir};
            tmax[i] = 1 + 4 * std::fabs(u(rng));
        }
        Hit packet_hits[kPacketSize];
        bool found[kPacketSize], occ[kPacketSize];
        closest_hits(world.data(), rays, kPacketSize, packet_hits, found);
        occluded(world.data(), rays, tmax, kPacketSize, occ);
        for (int i = 0; i < kPacketSize; ++i) {
            Hit single;
            ASSERT_EQ(found[i], closest_hit(world.data(), rays[i], single)) << packet << " " << i;
            if (found[i]) {
                EXPECT_EQ(packet_hits[i].t, single.t);
                EXPECT_EQ(packet_hits[i].prim.bits, single.prim.bits);
                EXPECT_EQ(packet_hits[i].b1, single.b1);
                ++hits;
            }
            ASSERT_EQ(occ[i], occluded(world.data(), rays[i], tmax[i])) << packet << " " << i;
            blocked += occ[i];
        }
    }
    EXPECT_GT(hits, 1000);
    EXPECT_GT(blocked, 200);  // both answers are exercised
}

TEST(Intersection, TransmittancePacketsGiveEachRayItsOwnBits) {
    // Shadow rays from one point toward an area light through a checkered glass sphere, a
    // glass mesh and an opaque blocker: the packet's products must equal the single rays' to
    // the bit, whatever order the traversal finds the crossings in.
    Scene s;
    Material glass;
    glass.transparency = 0.8;
    glass.color = {0.9, 0.7, 0.5};
    glass.pattern = CheckerPattern{{0.5, 0.9, 0.7}, 0.13};
    s.objects.push_back(Sphere{{0, 2, 0}, 0.8, glass});
    Mesh pane;
    pane.positions = {{-2, 3.2, -2}, {2, 3.2, -2}, {2, 3.3, 2}, {-2, 3.3, 2}};
    pane.triangles = {{0, 1, 2}, {0, 2, 3}};
    pane.material = glass;
    s.objects.push_back(pane);
    s.objects.push_back(Sphere{{0.9, 2.5, 0.3}, 0.2});
    // A field of small glass triangles beside and across the rays' way, so that the BVH is
    // large enough for packets to be used.
    Mesh field;
    for (int j = 0; j < 24; ++j) {
        for (int i = 0; i < 24; ++i) {
            const auto a = static_cast<std::uint32_t>(field.positions.size());
            const Vec3 p{-3 + i * 0.25, 1 + 0.05 * ((i + j) % 3), -3 + j * 0.25};
            field.positions.insert(field.positions.end(),
                                   {p, p + Vec3{0.1, 0, 0}, p + Vec3{0, 0.02, 0.1}});
            field.triangles.push_back({a, a + 1, a + 2});
        }
    }
    field.material = glass;
    s.objects.push_back(field);
    const World world(s);
    ASSERT_TRUE(packets_pay(world.data().bvh));  // else every packet goes ray by ray
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> u(-1, 1);
    int partial = 0;
    for (int packet = 0; packet < 200; ++packet) {
        const Vec3 origin{u(rng) * 0.3, 0, u(rng) * 0.3};
        Ray rays[kPacketSize];
        double tmax[kPacketSize];
        for (int i = 0; i < kPacketSize; ++i) {
            const Vec3 target{u(rng), 5, u(rng)};
            rays[i] = {origin, normalize(target - origin)};
            tmax[i] = length(target - origin);
        }
        BlockerHint packet_hint, single_hint;
        Color together[kPacketSize];
        transmittance(world.data(), rays, tmax, kPacketSize, packet_hint, together);
        for (int i = 0; i < kPacketSize; ++i) {
            const Color alone = transmittance(world.data(), rays[i], tmax[i], single_hint);
            ASSERT_EQ(together[i], alone) << packet << " " << i;
            partial += alone.x > 0 && alone.x < 1;
        }
    }
    EXPECT_GT(partial, 500);  // most rays cross glass: the products are exercised
}

TEST(Intersection, SmallScenesTraceRayByRay) {
    Scene s;
    s.objects.push_back(Sphere{{0, 0, 5}, 1});
    s.objects.push_back(Sphere{{2, 0, 5}, 1});
    EXPECT_FALSE(packets_pay(World(s).data().bvh));
}

TEST(Intersection, BlockerHintChangesOnlyTheSpeed) {
    Scene s;
    s.objects.push_back(Sphere{{0, 0, 5}, 1});
    s.objects.push_back(Plane{{0, 0, 20}, {0, 0, -1}});
    const World world(s);
    BlockerHint hint;
    EXPECT_EQ(transmittance(world.data(), {{0, 0, 0}, {0, 0, 1}}, 10, hint), (Color{0, 0, 0}));
    ASSERT_TRUE(hint.valid);
    EXPECT_EQ(hint.blocker.kind(), PrimKind::sphere);
    // A ray the hinted sphere does not block is judged on its own.
    EXPECT_EQ(transmittance(world.data(), {{3, 0, 0}, {0, 0, 1}}, 10, hint), (Color{1, 1, 1}));
    EXPECT_EQ(transmittance(world.data(), {{3, 0, 0}, {0, 0, 1}}, 30, hint), (Color{0, 0, 0}));
    EXPECT_EQ(hint.blocker.kind(), PrimKind::plane);
    EXPECT_EQ(transmittance(world.data(), {{0, 0, 0}, {0, 0, 1}}, 3, hint), (Color{1, 1, 1}));
}

}  // namespace
}  // namespace tessera::detail
