// The benchmark terrain of ../shared/peers/povray/gen_mesh.py (the POV-Ray mesh bench): an
// N x N grid over x in [-10, 10], z in [-6, 14], two triangles a cell, with smooth normals;
// and the scene of mesh.pov around it (a mirror sphere above it, one low point light).
#pragma once

#include <cmath>
#include <numbers>

#include "tessera/scene.h"

namespace tessera::bench {

inline double terrain_height(double x, double z) {
    return 0.90 * std::sin(0.45 * x + 0.3) * std::cos(0.38 * z) +
           0.45 * std::sin(1.10 * x + 0.70 * z) + 0.22 * std::cos(2.30 * x - 1.70 * z) +
           0.10 * std::sin(5.10 * x + 4.30 * z);
}

// Grid side for about `triangles` triangles (2 (n - 1)^2 of them).
inline int terrain_side(long triangles) {
    return std::max(2, static_cast<int>(std::lround(std::sqrt(triangles / 2.0))) + 1);
}

inline Mesh terrain(int n) {
    Mesh m;
    const double d = 20.0 / (n - 1);
    m.positions.reserve(static_cast<std::size_t>(n) * n);
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            const double x = -10 + i * d, z = -6 + j * d;
            m.positions.push_back({x, terrain_height(x, z), z});
        }
    }
    // Normals from central differences of the height field, as gen_mesh.py computes them.
    m.normals.resize(m.positions.size());
    for (int j = 0; j < n; ++j) {
        const int jm = std::max(j - 1, 0), jp = std::min(j + 1, n - 1);
        for (int i = 0; i < n; ++i) {
            const int im = std::max(i - 1, 0), ip = std::min(i + 1, n - 1);
            const double dhdx =
                (m.positions[j * n + ip].y - m.positions[j * n + im].y) / ((ip - im) * d);
            const double dhdz =
                (m.positions[jp * n + i].y - m.positions[jm * n + i].y) / ((jp - jm) * d);
            m.normals[j * n + i] = normalize(Vec3{-dhdx, 1, -dhdz});
        }
    }
    m.triangles.reserve(2 * static_cast<std::size_t>(n - 1) * (n - 1));
    for (int j = 0; j + 1 < n; ++j) {
        for (int i = 0; i + 1 < n; ++i) {
            const auto a = static_cast<std::uint32_t>(j * n + i), b = a + 1;
            const auto c = a + static_cast<std::uint32_t>(n), e = c + 1;
            m.triangles.push_back({a, b, e});
            m.triangles.push_back({a, e, c});
        }
    }
    return m;
}

// mesh.pov: the terrain, a mirror sphere hovering over it, a low light for long shadows,
// sky background, POV-Ray's 60-degree horizontal field of view as our vertical one.
inline Scene terrain_scene(long triangles, int width, int height) {
    Scene s;
    s.image = {width, height};
    const double half = std::tan(30 * std::numbers::pi / 180) * height / width;
    s.camera = {{0, 4.0, -9}, {0, 0.6, 3}, {0, 1, 0}, 2 * std::atan(half) * 180 / std::numbers::pi};
    s.render.max_depth = 8;
    s.render.background = {0.45, 0.62, 0.92};
    s.ambient = {0.05, 0.05, 0.05};
    Material ground;
    ground.color = {0.35, 0.60, 0.25};
    ground.diffuse = 0.8;
    ground.specular = 0.15;
    ground.shininess = 20;
    Mesh m = terrain(terrain_side(triangles));
    m.material = ground;
    s.objects.push_back(std::move(m));
    Material mirror;
    mirror.color = {0, 0, 0};
    mirror.diffuse = 0;
    mirror.specular = 0.6;
    mirror.shininess = 100;
    mirror.reflectivity = 0.9;
    s.objects.push_back(Sphere{{0, 2.6, 2}, 1.2, mirror});
    s.lights.push_back(PointLight{{-12, 5, -2}});
    return s;
}

}  // namespace tessera::bench
