// The shading model against numbers worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "tessera/world.h"
#include "trace/intersect.h"
#include "trace/pattern.h"
#include "trace/shading.h"

namespace tessera::detail {
namespace {

TEST(Shading, CheckerParityIsTheFloorsParity) {
    // The hand-made floor of floor_is_odd() against the library's, at the edges and at random.
    const auto by_library = [](double v) {
        const double f = std::floor(v);
        return std::fabs(f) < 0x1p53 && (static_cast<std::int64_t>(f) & 1) != 0;
    };
    std::vector<double> values = {0.0,
                                  -0.0,
                                  0.5,
                                  -0.5,
                                  1,
                                  -1,
                                  1.5,
                                  -1.5,
                                  2,
                                  -2,
                                  -1e-300,
                                  1e-300,
                                  0x1p52 + 1,
                                  -0x1p52 - 1,
                                  0x1p53 - 1,
                                  -(0x1p53 - 1),
                                  0x1p53,
                                  -0x1p53,
                                  0x1p60,
                                  4.999999999999999,
                                  -4.999999999999999,
                                  std::numeric_limits<double>::infinity(),
                                  -std::numeric_limits<double>::infinity(),
                                  std::numeric_limits<double>::quiet_NaN()};
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1e6, 1e6);
    for (int i = 0; i < 10000; ++i)
        values.push_back(u(rng) / (1 + i % 7));
    for (double v : values)
        EXPECT_EQ(floor_is_odd(v), by_library(v)) << v;
}

constexpr double kTol = 1e-12;

void expect_color(const Color& got, const Color& want, double tol = kTol) {
    EXPECT_NEAR(got.x, want.x, tol);
    EXPECT_NEAR(got.y, want.y, tol);
    EXPECT_NEAR(got.z, want.z, tol);
}

struct Traced {
    Color color;
    RenderStats stats;
};

Traced trace(const Scene& scene, const Ray& ray) {
    const World world(scene);
    Traced out;
    Tracer tracer(world.data(), out.stats);
    out.color = tracer.trace_camera(ray, 1234);
    return out;
}

Ray ray_from(const Vec3& origin, const Vec3& dir) {
    return {origin, normalize(dir)};
}

Material diffuse(const Color& c, double kd) {
    Material m;
    m.color = c;
    m.diffuse = kd;
    return m;
}

// A square polygon in the plane z = `z`, front toward -z (or +z with `front_plus_z`).
tessera::Polygon square_at_z(double z, bool front_plus_z, const Material& m) {
    std::vector<Vec3> v{{-1, -1, z}, {1, -1, z}, {1, 1, z}, {-1, 1, z}};  // ccw seen from +z
    if (!front_plus_z) std::reverse(v.begin(), v.end());
    return {v, m};
}

TEST(Shading, BlockShadowPacketsGiveEachPixelItsOwnColour) {
    // A rippled mesh under three point lights (with two, the order of a pixel's sum would not
    // show), a glass ball and an opaque one casting shadows on it and a mirror ball
    // reflecting it: blocks of camera rays shaded together (their shadow rays toward each
    // light in one packet) against each ray shaded alone. Colours, ray counts and
    // statistics must agree to the bit.
    Scene s;
    Mesh ground;
    const int n = 24;
    for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
            const double x = i * 0.25 - 3, z = j * 0.25 - 1;
            ground.positions.push_back({x, 0.15 * std::sin(3 * x) * std::cos(2 * z), z});
        }
    }
    for (std::uint32_t j = 0; j < n; ++j) {
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            ground.triangles.push_back({a, b, d});
            ground.triangles.push_back({a, d, c});
        }
    }
    Material grass = diffuse({0.4, 0.7, 0.3}, 0.8);
    grass.specular = 0.3;
    grass.shininess = 20;
    ground.material = grass;
    s.objects.push_back(ground);
    Material glass = diffuse({0.9, 0.8, 1}, 0.1);
    glass.transparency = 0.8;
    glass.ior = 1.5;
    s.objects.push_back(Sphere{{-0.8, 0.7, 2}, 0.5, glass});
    s.objects.push_back(Sphere{{0.8, 0.6, 3}, 0.4, diffuse({0.8, 0.2, 0.2}, 0.7)});
    Material mirror = diffuse({0, 0, 0}, 0);
    mirror.reflectivity = 0.9;
    s.objects.push_back(Sphere{{0.4, 0.45, 1}, 0.35, mirror});
    s.lights.push_back(PointLight{{-4, 5, -1}});
    s.lights.push_back(PointLight{{3, 3, 0}, {1, 0.9, 0.8}, 0.6});
    s.lights.push_back(PointLight{{0.5, 6, 4}, {0.7, 0.8, 1}, 0.3});
    s.ambient = {0.05, 0.05, 0.05};
    s.render.max_depth = 4;
    const World world(s);
    const WorldData& w = world.data();
    ASSERT_TRUE(block_shadow_packets_pay(w));

    RenderStats block_stats, alone_stats;
    Tracer block_tracer(w, block_stats), alone_tracer(w, alone_stats);
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> u(-1, 1);
    int lit = 0;
    for (int block = 0; block < 400; ++block) {
        const int count = 1 + block % kPacketSize;
        const Vec3 eye{u(rng) * 0.5, 2, -3};
        const Vec3 aim = normalize(Vec3{u(rng) * 0.6, -0.45 + 0.2 * u(rng), 1});
        Ray rays[kPacketSize];
        Hit hits[kPacketSize];
        bool found[kPacketSize];
        const Hit* hit_of[kPacketSize];
        SampleKey keys[kPacketSize];
        for (int i = 0; i < count; ++i) {
            rays[i] = {eye, normalize(aim + Vec3{i % 4 - 1.5, i / 4 - 1.5, 0} * 0.004)};
            keys[i] = SampleKey{rng()};
        }
        closest_hits(w, rays, count, hits, found);
        for (int i = 0; i < count; ++i)
            hit_of[i] = found[i] ? &hits[i] : nullptr;
        Color together[kPacketSize];
        std::uint64_t traced[kPacketSize];
        block_tracer.shade_camera(rays, hit_of, keys, count, together, traced);
        for (int i = 0; i < count; ++i) {
            const std::uint64_t before = alone_tracer.rays();
            const Color alone = alone_tracer.shade_camera(rays[i], hit_of[i], keys[i]);
            ASSERT_EQ(together[i], alone) << "block " << block << " ray " << i;
            ASSERT_EQ(traced[i], alone_tracer.rays() - before) << "block " << block;
            lit += alone.x > 2 * s.ambient.x;
        }
    }
    EXPECT_EQ(block_stats.rays(), alone_stats.rays());
    EXPECT_EQ(block_stats.shadow_rays, alone_stats.shadow_rays);
    EXPECT_EQ(block_stats.reflection_rays, alone_stats.reflection_rays);
    EXPECT_EQ(block_stats.camera_hits, alone_stats.camera_hits);
    EXPECT_GT(lit, 1000);                         // most pixels see light, and
    EXPECT_GT(block_stats.refraction_rays, 100);  // the glass and
    EXPECT_GT(block_stats.reflection_rays, 100);  // the mirror are in view
}

TEST(Shading, BlockShadowPacketsOnlyWhereTheyPay) {
    // Not on a small world (its light buffers serve it), nor on one of spheres (measured
    // slower), nor under an area light (whose many rays from one point make packets of
    // their own).
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> u(-5, 5);
    Scene mesh_scene;
    Mesh m;
    for (std::uint32_t i = 0; i < 400; ++i) {
        const Vec3 c{u(rng), u(rng), u(rng)};
        m.positions.insert(m.positions.end(), {c, c + Vec3{0.3, 0, 0}, c + Vec3{0, 0.3, 0}});
        m.triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
    }
    mesh_scene.objects.push_back(m);
    mesh_scene.lights.push_back(PointLight{{0, 10, 0}});
    EXPECT_TRUE(block_shadow_packets_pay(World(mesh_scene).data()));

    Scene small = mesh_scene;
    small.objects = {Sphere{{0, 0, 0}, 1}, Sphere{{2, 0, 0}, 1}};
    EXPECT_FALSE(block_shadow_packets_pay(World(small).data()));

    Scene spheres = mesh_scene;
    spheres.objects.clear();
    for (int i = 0; i < 400; ++i)
        spheres.objects.push_back(Sphere{{u(rng), u(rng), u(rng)}, 0.2});
    EXPECT_FALSE(block_shadow_packets_pay(World(spheres).data()));

    Scene area = mesh_scene;
    area.lights.push_back(RectLight{{0, 10, 0}, {1, 0, 0}, {0, 0, 1}});
    EXPECT_FALSE(block_shadow_packets_pay(World(area).data()));
}

TEST(Shading, DiffuseSphereUnderOnePointLight) {
    Scene s;
    s.ambient = {0.1, 0.1, 0.1};
    const Color c{1, 0.5, 0.25};
    s.objects.push_back(Sphere{{0, 0, 0}, 1, diffuse(c, 0.8)});
    s.lights.push_back(PointLight{{0, 3, -5}});
    // Hit (0, 0, -1) with normal (0, 0, -1); L = (0, 0.6, -0.8), so N.L = 0.8.
    const Traced t = trace(s, ray_from({0, 0, -5}, {0, 0, 1}));
    expect_color(t.color, c * (0.1 + 0.8 * 0.8));
    EXPECT_EQ(t.stats.shadow_rays, 1u);
    EXPECT_EQ(t.stats.camera_hits, 1u);
}

TEST(Shading, PhongHighlightAddsWhite) {
    Scene s;
    Material m = diffuse({1, 0.5, 0.25}, 0.8);
    m.specular = 0.5;
    m.shininess = 10;
    s.objects.push_back(Sphere{{0, 0, 0}, 1, m});
    s.lights.push_back(PointLight{{0, 3, -5}, {1, 1, 1}, 2});
    // R = 2 (N.L) N - L = (0, -0.6, -0.8), V = (0, 0, -1): R.V = 0.8.
    const double highlight = 0.5 * std::pow(0.8, 10);
    const Traced t = trace(s, ray_from({0, 0, -5}, {0, 0, 1}));
    expect_color(t.color, 2.0 * (m.color * (0.8 * 0.8) + Color{highlight, highlight, highlight}));
}

TEST(Shading, LightBehindTheSurfaceCastsNoShadowRay) {
    Scene s;
    s.objects.push_back(Sphere{{0, 0, 0}, 1});
    s.lights.push_back(PointLight{{0, 0, 5}});
    const Traced t = trace(s, ray_from({0, 0, -5}, {0, 0, 1}));
    expect_color(t.color, {0, 0, 0});
    EXPECT_EQ(t.stats.shadow_rays, 0u);
}

TEST(Shading, ShadowedPointGetsOnlyAmbient) {
    Scene s;
    s.ambient = {0.2, 0.2, 0.2};
    s.objects.push_back(Plane{{0, 0, 0}, {0, 1, 0}});
    s.objects.push_back(Sphere{{0, 2, 0}, 1});
    s.lights.push_back(PointLight{{0, 10, 0}});
    expect_color(trace(s, ray_from({0, 0.5, -5}, {0, -0.5, 5})).color, {0.2, 0.2, 0.2});
    // Beside the shadow: lit with N.L = 10 / sqrt(109).
    const double ndl = 10 / std::sqrt(109.0);
    expect_color(trace(s, ray_from({3, 0.5, -5}, {0, -0.5, 5})).color,
                 Color{1, 1, 1} * (0.2 + ndl));
}

TEST(Shading, ShadowThroughATransparentSphereCrossesItTwice) {
    Scene s;
    Material glass = diffuse({1, 1, 0.5}, 0);
    glass.transparency = 0.5;
    s.objects.push_back(Plane{{0, 0, 0}, {0, 1, 0}});
    s.objects.push_back(Sphere{{0, 2, 0}, 1, glass});
    s.lights.push_back(PointLight{{0, 10, 0}});
    // S = (0.5 * colour)^2 per channel.
    expect_color(trace(s, ray_from({0, 0.5, -5}, {0, -0.5, 5})).color, {0.25, 0.25, 0.0625});
}

TEST(Shading, MirrorReflectsWhatIsBehindTheViewer) {
    Scene s;
    s.ambient = {1, 1, 1};
    Material mirror = diffuse({0, 0, 0}, 0);
    mirror.reflectivity = 0.8;
    s.objects.push_back(Plane{{0, 0, 5}, {0, 0, -1}, mirror});
    s.objects.push_back(Sphere{{0, 0, -10}, 1, diffuse({1, 0, 0}, 0)});
    const Traced t = trace(s, ray_from({0, 0, 0}, {0, 0, 1}));
    expect_color(t.color, {0.8, 0, 0});
    EXPECT_EQ(t.stats.reflection_rays, 1u);
}

TEST(Shading, GlassSlabAtNormalIncidence) {
    Scene s;
    s.render.background = {0.2, 0.4, 0.6};
    Material glass = diffuse({1, 1, 1}, 0);
    glass.transparency = 0.9;
    glass.ior = 1.5;
    s.objects.push_back(square_at_z(2, false, glass));  // front toward the viewer
    s.objects.push_back(square_at_z(3, true, glass));   // front away: the slab's far side
    const Traced t = trace(s, ray_from({0.1, 0.2, 0}, {0, 0, 1}));
    expect_color(t.color, Color{0.2, 0.4, 0.6} * 0.81);
    EXPECT_EQ(t.stats.refraction_rays, 2u);
}

// A ray inside glass (below the plane y = 0, whose front faces +y) going up at `degrees`
// from the normal; above: a red plane lit by ambient light; below: a blue background.
Traced ray_inside_glass(double degrees) {
    Scene s;
    s.ambient = {1, 1, 1};
    s.render.background = {0, 0, 1};
    Material glass = diffuse({0, 0, 0}, 0);
    glass.transparency = 0.9;
    glass.reflectivity = 0.1;
    glass.ior = 1.5;
    s.objects.push_back(Plane{{0, 0, 0}, {0, 1, 0}, glass});
    s.objects.push_back(Plane{{0, 1, 0}, {0, -1, 0}, diffuse({1, 0, 0}, 0)});
    const double a = degrees * std::numbers::pi / 180;
    return trace(s, ray_from({0, -1, 0}, {std::sin(a), std::cos(a), 0}));
}

TEST(Shading, RefractionBelowTheCriticalAngle) {
    const Traced t = ray_inside_glass(30);
    expect_color(t.color, {0.9, 0, 0.1});
    EXPECT_EQ(t.stats.refraction_rays, 1u);
    EXPECT_EQ(t.stats.reflection_rays, 1u);
}

TEST(Shading, TotalInternalReflectionGivesItsWeightToTheReflection) {
    const Traced t = ray_inside_glass(60);
    expect_color(t.color, {0, 0, 1});
    EXPECT_EQ(t.stats.refraction_rays, 0u);
    EXPECT_EQ(t.stats.reflection_rays, 1u);
}

TEST(Shading, CriticalAngleSeparatesTheTwoCases) {
    const double critical = std::asin(1 / 1.5) * 180 / std::numbers::pi;
    EXPECT_EQ(ray_inside_glass(critical - 1e-6).stats.refraction_rays, 1u);
    EXPECT_EQ(ray_inside_glass(critical + 1e-6).stats.refraction_rays, 0u);
    for (double d : {critical - 1e-9, critical, critical + 1e-9}) {
        const Color c = ray_inside_glass(d).color;
        EXPECT_TRUE(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z));
    }
}

TEST(Shading, MinWeightAndMaxDepthPruneChildRays) {
    Scene s;
    Material mirror = diffuse({0, 0, 0}, 0);
    mirror.reflectivity = 0.5;
    s.objects.push_back(Plane{{0, 0, 5}, {0, 0, -1}, mirror});
    s.objects.push_back(Plane{{0, 0, -5}, {0, 0, 1}, mirror});
    s.render.min_weight = 0.1;  // weights 0.5, 0.25, 0.125 are traced; 0.0625 is not
    EXPECT_EQ(trace(s, ray_from({0, 0, 0}, {0, 0, 1})).stats.reflection_rays, 3u);
    s.render.min_weight = 0;
    s.render.max_depth = 2;  // depths 1 and 2 only
    EXPECT_EQ(trace(s, ray_from({0, 0, 0}, {0, 0, 1})).stats.reflection_rays, 2u);
    s.render.max_depth = 0;
    EXPECT_EQ(trace(s, ray_from({0, 0, 0}, {0, 0, 1})).stats.reflection_rays, 0u);
}

TEST(Shading, CheckerAlternatesByCube) {
    Scene s;
    s.ambient = {1, 1, 1};
    Material floor = diffuse({1, 1, 1}, 0);
    floor.pattern = CheckerPattern{{0, 0, 0}, 2};
    s.objects.push_back(Plane{{0, 0, 0}, {0, 1, 0}, floor});
    // Points (1, 0, 1) and (3, 0, 1) lie in neighbouring cubes; y = 0 exactly (snapped).
    expect_color(trace(s, ray_from({1, 5, 1}, {0, -1, 0})).color, {1, 1, 1});
    expect_color(trace(s, ray_from({3, 5, 1}, {0, -1, 0})).color, {0, 0, 0});
    expect_color(trace(s, ray_from({-1, 5, 1}, {0, -1, 0})).color, {0, 0, 0});
    expect_color(trace(s, ray_from({-1, 5, -1}, {0, -1, 0})).color, {1, 1, 1});
    // A slanted ray onto the same point gives the same cube as the vertical one.
    expect_color(trace(s, ray_from({1 - 7.3, 5, 1 + 2.1}, {7.3, -5, -2.1})).color, {1, 1, 1});
}

TEST(Shading, AreaLightSamplesShareItsIntensity) {
    Scene s;
    s.objects.push_back(Plane{{0, 0, 0}, {0, 1, 0}});
    // A tiny light straight above: every sample has N.L = 1 to within 1e-12.
    s.lights.push_back(RectLight{{-1e-7, 1, -1e-7}, {2e-7, 0, 0}, {0, 0, 2e-7}, {1, 1, 1}, 0.6, 9});
    const Traced t = trace(s, ray_from({0, 1, -1}, {0, -1, 1}));
    expect_color(t.color, {0.6, 0.6, 0.6}, 1e-9);
    EXPECT_EQ(t.stats.shadow_rays, 9u);
}

}  // namespace
}  // namespace tessera::detail
