// A test-only copy of the renderer's Whitted model (shading.cpp: Tracer::shade and direct)
// in which the origin of every ray that leaves a surface comes from a policy: Tessera's
// bounded-error offset, or the tutorial's fixed epsilon. The renderer itself has no switch
// for this; the copy goes through the library's own queries (closest_hit, surface_at,
// transmittance) and differs from Tracer only where the policy is called. With Tessera's
// policy it gives the renderer's very image (a test checks it), so whatever the fixed
// epsilon changes is the epsilon's doing. Shadow rays leave the smooth surface of smooth
// triangles (terminator.h) when asked, as Tracer::direct() does. Point lights and one sample per
// pixel only: the Whitted scene's model.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <vector>

#include "core/portable_math.h"
#include "naive_methods.h"
#include "tessera/image.h"
#include "tessera/world.h"
#include "trace/intersect.h"
#include "trace/pattern.h"
#include "trace/surface.h"
#include "trace/terminator.h"
#include "world/world_data.h"

namespace tessera::testing {

// Where a ray leaving surface `s` in direction `dir` starts.
using OffsetPolicy = std::function<Vec3(const detail::Surface& s, const Vec3& dir)>;

inline OffsetPolicy tessera_offsets() {
    return [](const detail::Surface& s, const Vec3& dir) { return detail::offset_origin(s, dir); };
}
inline OffsetPolicy fixed_epsilon(double epsilon) {
    return [epsilon](const detail::Surface& s, const Vec3& dir) {
        return naive::fixed_offset(s, dir, epsilon);
    };
}

class OffsetTracer {
  public:
    // With `lift_shadow_origins`, shadow rays leave the smooth surface of smooth-shaded
    // triangles (terminator.h's shadow_surface), as Tracer::direct() does.
    OffsetTracer(const detail::WorldData& w, OffsetPolicy policy, bool lift_shadow_origins = false)
        : w_(w), policy_(std::move(policy)), lift_(lift_shadow_origins), hints_(w.lights.size()) {
        for (const detail::LightSource& l : w.lights) {
            if (l.area) throw std::invalid_argument("OffsetTracer: point lights only");
        }
        if (w.settings.samples != 1 || w.settings.adaptive) {
            throw std::invalid_argument("OffsetTracer: one sample per pixel only");
        }
    }

    // The image as render() would make it: one ray through each pixel's centre.
    Image render() {
        Image image(w_.image.width, w_.image.height);
        for (int y = 0; y < w_.image.height; ++y) {
            for (int x = 0; x < w_.image.width; ++x)
                image.set(x, y, trace(w_.camera.ray(x + 0.5, y + 0.5), 0, 1.0));
        }
        return image;
    }

    Color trace(const detail::Ray& ray, int depth, double weight) {
        detail::Hit hit;
        if (!detail::closest_hit(w_, ray, hit)) return w_.settings.background;
        return shade(ray, detail::surface_at(w_, ray, hit), depth, weight);
    }

  private:
    Color shade(const detail::Ray& ray, const detail::Surface& s, int depth, double weight) {
        const Material& m = w_.materials[s.material];
        const Color c = detail::surface_color(m, s.point);
        const bool from_back = dot(ray.dir, s.normal) > 0;
        const Vec3 facing = from_back ? -s.normal : s.normal;
        Vec3 n = from_back ? -s.shading_normal : s.shading_normal;
        const Vec3 view = -ray.dir;
        Color color = w_.ambient * c;
        if (m.diffuse > 0 || m.specular > 0) color += direct(s, n, view, m, c);
        if (depth >= w_.settings.max_depth) return color;
        if (dot(n, view) <= 0) n = facing;
        const double cos_i = dot(n, view);
        const double min_weight = w_.settings.min_weight;
        double reflectivity = m.reflectivity;
        if (m.transparency > 0) {
            const double eta = from_back ? m.ior : 1.0 / m.ior;
            const double k = 1 - eta * eta * (1 - cos_i * cos_i);
            if (k < 0) {
                reflectivity += m.transparency;
            } else if (weight * m.transparency >= min_weight) {
                const Vec3 dir = normalize(eta * ray.dir + (eta * cos_i - std::sqrt(k)) * n);
                color += m.transparency *
                         trace({policy_(s, dir), dir}, depth + 1, weight * m.transparency);
            }
        }
        if (reflectivity > 0 && weight * reflectivity >= min_weight) {
            const Vec3 dir = normalize(ray.dir + 2 * cos_i * n);
            color += reflectivity * trace({policy_(s, dir), dir}, depth + 1, weight * reflectivity);
        }
        return color;
    }

    Color direct(const detail::Surface& s, const Vec3& n, const Vec3& view, const Material& m,
                 const Color& c) {
        Color sum;
        const detail::Surface from = lift_ ? detail::shadow_surface(w_, s, view) : s;
        for (std::size_t li = 0; li < w_.lights.size(); ++li) {
            const detail::LightSource& light = w_.lights[li];
            const Vec3 to_light = light.position - s.point;
            const double distance = length(to_light);
            if (!(distance > 0)) continue;
            const Vec3 l = to_light / distance;
            const double n_dot_l = dot(n, l);
            if (n_dot_l <= 0) continue;
            const Vec3 origin = policy_(from, l);
            const Color shadow =
                detail::transmittance(w_, {origin, l}, length(light.position - origin), hints_[li]);
            if (max_component(shadow) <= 0) continue;
            Color term = m.diffuse * n_dot_l * c;
            if (m.specular > 0) {
                const Vec3 r = 2 * n_dot_l * n - l;
                const double r_dot_v = dot(r, view);
                if (r_dot_v > 0) {
                    const double highlight =
                        m.specular * detail::portable_pow(r_dot_v, m.shininess);
                    term += Color{highlight, highlight, highlight};
                }
            }
            sum += shadow * light.power * term;
        }
        return sum;
    }

    const detail::WorldData& w_;
    OffsetPolicy policy_;
    bool lift_;
    std::vector<detail::BlockerHint> hints_;
};

}  // namespace tessera::testing
