#include "cluttered_scene.h"

#include <utility>

// GCC 12 and later warn that a moved std::variant holding a std::string "may be used
// uninitialized" once -O3 inlines its move (a known false positive, e.g. boostorg/variant2
// issue 55): the scene's objects and their material references are such variants.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace tessera::detail {
namespace {

Material glass(const Color& c) {
    Material m;
    m.color = c;
    m.transparency = 0.7;
    return m;
}

}  // namespace

Scene cluttered_scene(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1, 1);
    Scene s;
    s.objects.push_back(Plane{{0, 0, 0}, {0, 1, 0}});
    for (int i = 0; i < 14; ++i) {
        const Vec3 c{4 * u(rng), 2.5 + 2 * u(rng), 4 * u(rng)};
        const double r = i % 3 == 0 ? 0.02 : 0.3 + 0.2 * u(rng);
        Sphere sphere{c, r, {}};
        if (i % 2) sphere.material = glass({0.9, 0.5, 0.2});
        s.objects.push_back(std::move(sphere));
    }
    for (int i = 0; i < 8; ++i) {
        const Vec3 c{4 * u(rng), 2.5 + 2 * u(rng), 4 * u(rng)};
        const Vec3 a{0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)};
        const Vec3 b{0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)};
        Polygon polygon{{c, c + a, c + a + b, c + b}, {}};
        if (i % 2) polygon.material = glass({0.3, 0.8, 0.9});
        s.objects.push_back(std::move(polygon));
    }
    Mesh m;
    for (int i = 0; i < 12; ++i) {
        const Vec3 c{4 * u(rng), 2.5 + 2 * u(rng), 4 * u(rng)};
        const auto k = static_cast<std::uint32_t>(m.positions.size());
        m.positions.push_back(c);
        m.positions.push_back(c + Vec3{0.4 * u(rng), 0.1 * u(rng), 0.4 * u(rng)});
        m.positions.push_back(c + Vec3{0.4 * u(rng), 0.1 * u(rng), 0.4 * u(rng)});
        m.triangles.push_back({k, k + 1, k + 2});
    }
    m.material = glass({0.6, 0.6, 0.9});
    s.objects.push_back(std::move(m));
    return s;
}

}  // namespace tessera::detail
