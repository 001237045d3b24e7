#include "intersect.h"

#include <cmath>

#include "pattern.h"

namespace tessera::detail {
namespace {

// Error bounds below are generous multiples of the worst rounding of the arithmetic that
// computes each point: a ray that leaves a surface must start on its side of it.
constexpr int kErrorTerms = 8;

bool polygon_hit(const WorldData& w, const PolygonShape& p, const Ray& ray, double tmax,
                 double& t) {
    const PlaneShape plane{p.point, p.normal};
    if (!plane_hit(plane, ray.origin, ray.dir, t) || !(t > 0 && t < tmax)) return false;
    const Vec3 q = ray.origin + t * ray.dir;
    return point_in_polygon(&w.polygon_vertices[p.first], p.count, q[p.axis_u], q[p.axis_v]);
}

// The nearer root of the sphere in (0, tmax), if any.
bool sphere_hit(const SphereShape& s, const Ray& ray, double tmax, double& t) {
    double t0, t1;
    if (!sphere_roots(s, ray.origin, ray.dir, t0, t1)) return false;
    t = t0 > 0 ? t0 : t1;
    return t > 0 && t < tmax;
}

constexpr std::uint32_t kNoObject = 0xffffffffu;

// Crossings of one shadow ray, remembered per mesh so that a ray through the edge shared by
// two triangles (which the watertight test reports in both) counts as one crossing.
class CrossingLog {
  public:
    bool seen(std::uint32_t object, double t) {
        for (int i = 0; i < size_; ++i) {
            if (object_[i] == object && std::fabs(t_[i] - t) <= 1e-9 * t) return true;
        }
        if (size_ < kCapacity) {
            object_[size_] = object;
            t_[size_] = t;
            ++size_;
        }
        return false;
    }

  private:
    static constexpr int kCapacity = 32;
    std::uint32_t object_[kCapacity];
    double t_[kCapacity];
    int size_ = 0;
};

}  // namespace

bool closest_hit(const WorldData& w, const Ray& ray, Hit& hit) {
    double tmax = std::numeric_limits<double>::infinity();
    bool found = false;
    for (std::uint32_t i = 0; i < w.planes.size(); ++i) {
        double t;
        if (plane_hit(w.planes[i], ray.origin, ray.dir, t) && t > 0 && t < tmax) {
            tmax = t;
            hit = {t, PrimRef::make(PrimKind::plane, i)};
            found = true;
        }
    }
    const TraversalRay tray(ray);
    w.bvh.traverse(tray, tmax, [&](std::uint32_t first, std::uint32_t count, double& t_max) {
        for (std::uint32_t i = first; i < first + count; ++i) {
            const PrimRef ref = w.items[i];
            double t;
            switch (ref.kind()) {
                case PrimKind::triangle: {
                    TriangleHit th;
                    if (intersect_triangle(w.triangles[ref.index()], tray, t_max, th)) {
                        t_max = th.t;
                        hit = {th.t, ref, th.b0, th.b1, th.b2};
                        found = true;
                    }
                    break;
                }
                case PrimKind::sphere:
                    if (sphere_hit(w.spheres[ref.index()], ray, t_max, t)) {
                        t_max = t;
                        hit = {t, ref};
                        found = true;
                    }
                    break;
                case PrimKind::polygon:
                    if (polygon_hit(w, w.polygons[ref.index()], ray, t_max, t)) {
                        t_max = t;
                        hit = {t, ref};
                        found = true;
                    }
                    break;
                case PrimKind::plane:  // planes are not BVH items
                    break;
            }
        }
        return false;
    });
    return found;
}

Surface surface_at(const WorldData& w, const Ray& ray, const Hit& hit) {
    Surface s;
    const Vec3 along = ray.origin + hit.t * ray.dir;
    const std::uint32_t i = hit.prim.index();
    switch (hit.prim.kind()) {
        case PrimKind::plane: {
            const PlaneShape& p = w.planes[i];
            s.point = snap_to_plane(along, p.point, p.normal);
            s.error = gamma(kErrorTerms) * (abs(s.point) + abs(p.point));
            s.normal = s.shading_normal = p.normal;
            s.material = w.plane_material[i];
            break;
        }
        case PrimKind::triangle: {
            const TriangleShape& t = w.triangles[i];
            const TriangleInfo& info = w.triangle_info[i];
            const Vec3 a = hit.b0 * t.p0, b = hit.b1 * t.p1, c = hit.b2 * t.p2;
            s.point = a + b + c;
            s.error = gamma(kErrorTerms) * (abs(a) + abs(b) + abs(c));
            s.normal = normalize(cross(t.p1 - t.p0, t.p2 - t.p0));
            s.shading_normal = s.normal;
            if (info.normals != kNoNormals) {
                const auto& n = w.vertex_normals[info.normals];
                const Vec3 interpolated = hit.b0 * n[0] + hit.b1 * n[1] + hit.b2 * n[2];
                const double len = length(interpolated);
                if (len > 0) s.shading_normal = interpolated / len;
            }
            s.material = info.material;
            break;
        }
        case PrimKind::sphere: {
            const SphereShape& sphere = w.spheres[i];
            s.normal = normalize(along - sphere.center);
            const Vec3 radial = sphere.radius * s.normal;
            s.point = sphere.center + radial;
            s.error = gamma(kErrorTerms) * (abs(radial) + abs(s.point));
            s.shading_normal = s.normal;
            s.material = w.sphere_material[i];
            break;
        }
        case PrimKind::polygon: {
            const PolygonShape& p = w.polygons[i];
            s.point = snap_to_plane(along, p.point, p.normal);
            s.error = gamma(kErrorTerms) * (abs(s.point) + abs(p.point));
            s.normal = s.shading_normal = p.normal;
            s.material = w.polygon_material[i];
            break;
        }
    }
    if (dot(s.shading_normal, s.normal) < 0) s.shading_normal = -s.shading_normal;
    return s;
}

namespace {

// Calls cross(material, t, object) for every crossing of primitive `ref` by the ray in
// (0, tmax), until it returns false; returns false if it did.
template <class Cross>
bool crossings(const WorldData& w, PrimRef ref, const Ray& ray, const TraversalRay& tray,
               double tmax, Cross&& cross) {
    const std::uint32_t k = ref.index();
    double t;
    switch (ref.kind()) {
        case PrimKind::triangle: {
            TriangleHit th;
            if (!intersect_triangle(w.triangles[k], tray, tmax, th)) return true;
            const TriangleInfo& info = w.triangle_info[k];
            return cross(info.material, th.t, info.object);
        }
        case PrimKind::sphere: {
            double t0, t1;
            if (!sphere_roots(w.spheres[k], ray.origin, ray.dir, t0, t1)) return true;
            const std::uint32_t m = w.sphere_material[k];
            if (t0 > 0 && t0 < tmax && !cross(m, t0, kNoObject)) return false;
            return !(t1 > 0 && t1 < tmax) || cross(m, t1, kNoObject);
        }
        case PrimKind::polygon:
            return !polygon_hit(w, w.polygons[k], ray, tmax, t) ||
                   cross(w.polygon_material[k], t, kNoObject);
        case PrimKind::plane:
            return !(plane_hit(w.planes[k], ray.origin, ray.dir, t) && t > 0 && t < tmax) ||
                   cross(w.plane_material[k], t, kNoObject);
    }
    return true;
}

}  // namespace

Color transmittance(const WorldData& w, const Ray& ray, double tmax, BlockerHint& hint) {
    const TraversalRay tray(ray);
    if (hint.valid) {
        const bool clear = crossings(w, hint.blocker, ray, tray, tmax,
                                     [](std::uint32_t, double, std::uint32_t) { return false; });
        if (!clear) return {0, 0, 0};
    }
    Color factor{1, 1, 1};
    CrossingLog log;
    PrimRef current{0};
    // Returns false once the light is fully blocked.
    auto cross = [&](std::uint32_t material, double t, std::uint32_t object) {
        const Material& m = w.materials[material];
        if (m.transparency == 0) {
            factor = {0, 0, 0};
            hint = {true, current};
            return false;
        }
        if (object != kNoObject && log.seen(object, t)) return true;
        factor = factor * (m.transparency * surface_color(m, ray.origin + t * ray.dir));
        return max_component(factor) > 0;
    };
    for (std::uint32_t i = 0; i < w.planes.size(); ++i) {
        current = PrimRef::make(PrimKind::plane, i);
        if (!crossings(w, current, ray, tray, tmax, cross)) return factor;
    }
    double t_limit = tmax;
    w.bvh.traverse(tray, t_limit, [&](std::uint32_t first, std::uint32_t count, double&) {
        for (std::uint32_t i = first; i < first + count; ++i) {
            current = w.items[i];
            if (!crossings(w, current, ray, tray, tmax, cross)) return true;
        }
        return false;
    });
    return factor;
}

}  // namespace tessera::detail
