// A ray through a glass sphere against Snell's law worked by hand. A ray parallel to the axis
// at height b = sin(theta_i) meets the unit sphere at angle theta_i of incidence, bends to
// theta_t = asin(sin(theta_i) / ior), crosses a chord that subtends pi - 2 theta_t at the
// centre, and leaves at theta_t inside / theta_i outside again: it exits at the polar angle
// 2 theta_t - theta_i (from the +z axis, toward +y) and has turned by 2 (theta_i - theta_t)
// toward the axis. The tracer's own intersection, surface and refraction code follows it.
#include <gtest/gtest.h>

#include <cmath>

#include "tessera/world.h"
#include "trace/intersect.h"
#include "trace/refraction.h"
#include "trace/surface.h"

namespace tessera::detail {
namespace {

struct Exit {
    Vec3 point, dir;
};

// Follows the ray into the sphere and out, as Tracer::shade does for a transparent surface.
Exit through(const WorldData& w, const Ray& in, double ior) {
    Hit hit;
    EXPECT_TRUE(closest_hit(w, in, hit));
    const Surface entry = surface_at(w, in, hit);
    const Vec3 n_in = dot(in.dir, entry.normal) > 0 ? -entry.normal : entry.normal;
    const auto inside_dir = refract(in.dir, n_in, 1 / ior);
    EXPECT_TRUE(inside_dir.has_value());
    const Ray inside{offset_origin(entry, *inside_dir), *inside_dir};
    EXPECT_TRUE(closest_hit(w, inside, hit));
    const Surface exit = surface_at(w, inside, hit);
    const Vec3 n_out = dot(inside.dir, exit.normal) > 0 ? -exit.normal : exit.normal;
    const auto out_dir = refract(inside.dir, n_out, ior);
    EXPECT_TRUE(out_dir.has_value());
    return {exit.point, out_dir.value_or(Vec3{})};
}

TEST(GlassSphereRefraction, ExitPointAndDirectionFollowSnell) {
    const double ior = 1.5;
    Scene s;
    Material glass;
    glass.transparency = 1;
    glass.ior = ior;
    s.objects.push_back(Sphere{{0, 0, 0}, 1, glass});
    const World world(s);
    for (double b : {0.0, 0.1, 0.35, 0.6, 0.8, 0.95}) {
        const Exit e = through(world.data(), {{0, b, -5}, {0, 0, 1}}, ior);
        const double theta_i = std::asin(b), theta_t = std::asin(b / ior);
        const double exit_angle = 2 * theta_t - theta_i, turn = 2 * (theta_i - theta_t);
        // Round-off of a few operations on numbers of order 1, and the offset of the inner
        // ray's origin (a few ulps of the coordinates) shifting the exit along the chord.
        const double tol = 1e-12;
        EXPECT_NEAR(e.point.x, 0, tol) << b;
        EXPECT_NEAR(e.point.y, std::sin(exit_angle), tol) << b;
        EXPECT_NEAR(e.point.z, std::cos(exit_angle), tol) << b;
        EXPECT_NEAR(e.dir.x, 0, tol) << b;
        EXPECT_NEAR(e.dir.y, -std::sin(turn), tol) << b;
        EXPECT_NEAR(e.dir.z, std::cos(turn), tol) << b;
    }
}

TEST(GlassSphereRefraction, TotalInternalReflectionPastTheCriticalAngle) {
    // Inside glass of index 1.5, a ray at 45 degrees to the normal is past the critical angle
    // asin(1 / 1.5) = 41.8 degrees; at 40 degrees it is not.
    const Vec3 n{0, 0, -1};  // facing the ray, which runs toward +z
    const double ior = 1.5;
    const auto at = [&](double degrees) {
        const double a = degrees * 3.14159265358979323846 / 180;
        return refract({0, std::sin(a), std::cos(a)}, n, ior);
    };
    EXPECT_FALSE(at(45).has_value());
    const auto bent = at(40);
    ASSERT_TRUE(bent.has_value());
    EXPECT_NEAR(std::asin(bent->y), std::asin(ior * std::sin(40 * 3.14159265358979323846 / 180)),
                1e-12);
}

}  // namespace
}  // namespace tessera::detail
