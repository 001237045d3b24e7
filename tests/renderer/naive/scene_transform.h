// A scene moved and resized as a whole: every position, radius, pattern size and light
// multiplied by `scale`, then moved by `translate` (directions, angles and colours untouched),
// so that an exact renderer would draw the very same image. The stability tests and
// bench/stability render the Whitted scene this way from 1e-4 to 1e5 times its size.
#pragma once

#include <cmath>
#include <variant>

#include "tessera/scene.h"

namespace tessera::testing {

namespace detail_transform {

inline void scale_material(Material& m, double scale) {
    if (m.pattern) m.pattern->size *= scale;
}
inline void scale_material(MaterialRef& ref, double scale) {
    if (auto* m = std::get_if<Material>(&ref)) scale_material(*m, scale);
}

}  // namespace detail_transform

inline Scene transform_scene(Scene s, double scale, const Vec3& translate) {
    using detail_transform::scale_material;
    auto point = [&](const Vec3& p) { return p * scale + translate; };
    s.camera.position = point(s.camera.position);
    s.camera.look_at = point(s.camera.look_at);
    for (auto& [name, m] : s.materials)
        scale_material(m, scale);
    for (Light& light : s.lights) {
        if (auto* p = std::get_if<PointLight>(&light)) {
            p->position = point(p->position);
        } else {
            auto& r = std::get<RectLight>(light);
            r.corner = point(r.corner);
            r.edge_u = r.edge_u * scale;
            r.edge_v = r.edge_v * scale;
        }
    }
    for (Object& o : s.objects) {
        if (auto* sphere = std::get_if<Sphere>(&o)) {
            sphere->center = point(sphere->center);
            sphere->radius *= scale;
            scale_material(sphere->material, scale);
        } else if (auto* plane = std::get_if<Plane>(&o)) {
            plane->point = point(plane->point);
            scale_material(plane->material, scale);
        } else if (auto* polygon = std::get_if<Polygon>(&o)) {
            for (Vec3& v : polygon->vertices)
                v = point(v);
            scale_material(polygon->material, scale);
        } else if (auto* triangle = std::get_if<Triangle>(&o)) {
            for (Vec3& v : triangle->vertices)
                v = point(v);
            scale_material(triangle->material, scale);
        } else {
            // p -> R (s p) + t becomes R (scale s p) + scale t + translate.
            auto& mesh = std::get<Mesh>(o);
            mesh.transform.scale = mesh.transform.scale * scale;
            mesh.transform.translate = point(mesh.transform.translate);
            scale_material(mesh.material, scale);
        }
    }
    return s;
}

// A translation of about `distance` along (1, 1, 1) that keeps a 3D checker of cube side
// `cell` (already scaled) the same: an even number of cells on every axis, and one that
// survives rounding, (n * cell) / cell == n, so that a floor lying exactly on a cube boundary
// (y = 0, as in the Whitted scene) stays on the same side of it. Without this, moving the
// scene would swap the checker's colours for reasons that have nothing to do with rays.
inline Vec3 checker_safe_translation(double distance, double cell) {
    if (distance == 0) return {0, 0, 0};
    double n = 2 * std::ceil(distance / cell / 2);
    while ((n * cell) / cell != n)
        n += 2;
    const double t = n * cell;
    return {t, t, t};
}

}  // namespace tessera::testing
