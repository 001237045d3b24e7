// The shading model against numbers worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "pattern.h"
#include "shading.h"
#include "tessera/world.h"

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
