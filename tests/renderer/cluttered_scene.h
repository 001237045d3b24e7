// A test scene for the shadow-ray culls (bundle_cull.h, light_buffer.h): a few dozen objects
// of every bounded kind, opaque and transparent, scattered above a floor.
#pragma once

#include <random>

#include "tessera/scene.h"

namespace tessera::detail {

inline Material glass(const Color& c) {
    Material m;
    m.color = c;
    m.transparency = 0.7;
    return m;
}

// A few dozen objects of every bounded kind, opaque and transparent, scattered between a
// floor and a rectangular light, some of them thin and small so that rays graze them.
inline Scene cluttered_scene(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1, 1);
    Scene s;
    s.objects.push_back(Plane{{0, 0, 0}, {0, 1, 0}});
    for (int i = 0; i < 14; ++i) {
        const Vec3 c{4 * u(rng), 2.5 + 2 * u(rng), 4 * u(rng)};
        const double r = i % 3 == 0 ? 0.02 : 0.3 + 0.2 * u(rng);
        s.objects.push_back(
            Sphere{c, r, i % 2 ? MaterialRef{glass({0.9, 0.5, 0.2})} : MaterialRef{}});
    }
    for (int i = 0; i < 8; ++i) {
        const Vec3 c{4 * u(rng), 2.5 + 2 * u(rng), 4 * u(rng)};
        const Vec3 a{0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)};
        const Vec3 b{0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)};
        s.objects.push_back(Polygon{{c, c + a, c + a + b, c + b},
                                    i % 2 ? MaterialRef{glass({0.3, 0.8, 0.9})} : MaterialRef{}});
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
    s.objects.push_back(m);
    return s;
}

}  // namespace tessera::detail
