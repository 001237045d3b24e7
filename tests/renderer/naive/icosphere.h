// A closed triangle mesh of a sphere: an icosahedron whose triangles are split in four
// `levels` times, the new vertices pushed onto the sphere (20 * 4^levels triangles). Every
// vertex is stored once and shared by index, so edges are shared exactly: a watertight mesh.
// Triangles run counter-clockwise seen from outside; the vertex normals are the sphere's.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "tessera/scene.h"

namespace tessera::testing {

inline Mesh icosphere(int levels, double radius = 1) {
    const double g = (1 + std::sqrt(5.0)) / 2;
    std::vector<Vec3> unit = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                              {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                              {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
    for (Vec3& v : unit)
        v = normalize(v);
    std::vector<Index3> faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    for (int level = 0; level < levels; ++level) {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
        auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            auto [it, inserted] = midpoints.try_emplace(key, 0);
            if (inserted) {
                it->second = static_cast<std::uint32_t>(unit.size());
                unit.push_back(normalize(unit[a] + unit[b]));
            }
            return it->second;
        };
        std::vector<Index3> finer;
        finer.reserve(faces.size() * 4);
        for (const Index3& f : faces) {
            const std::uint32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]),
                                ca = midpoint(f[2], f[0]);
            finer.push_back({f[0], ab, ca});
            finer.push_back({f[1], bc, ab});
            finer.push_back({f[2], ca, bc});
            finer.push_back({ab, bc, ca});
        }
        faces = std::move(finer);
    }
    Mesh m;
    m.triangles = std::move(faces);
    m.normals = unit;
    m.positions.reserve(unit.size());
    for (const Vec3& v : unit)
        m.positions.push_back(v * radius);
    return m;
}

}  // namespace tessera::testing
