#include "intersect.h"

#include <cmath>
#include <limits>
#include <optional>

#include "pattern.h"

namespace tessera::detail {
namespace {

// Error bounds below are generous multiples of the worst rounding of the arithmetic that
// computes each point: a ray that leaves a surface must start on its side of it.
constexpr int kErrorTerms = 8;
constexpr std::uint32_t kNoObject = 0xffffffffu;

bool polygon_hit(const WorldData& w, const PolygonShape& p, const Ray& ray, double tmax,
                 double& t) {
    const PlaneShape plane{p.point, p.normal};
    if (!plane_hit(plane, ray.origin, ray.dir, t) || !(t > 0 && t <= tmax)) return false;
    const Vec3 q = ray.origin + t * ray.dir;
    return point_in_polygon(&w.polygon_vertices[p.first], p.count, q[p.axis_u], q[p.axis_v]);
}

// The nearer root of the sphere in (0, tmax], if any.
bool sphere_hit(const SphereShape& s, const Ray& ray, double tmax, double& t) {
    double t0, t1;
    if (!sphere_roots(s, ray.origin, ray.dir, t0, t1)) return false;
    t = t0 > 0 ? t0 : t1;
    return t > 0 && t <= tmax;
}

// The ray as the leaf tests want it: the double ray, its shear for the triangle blocks, and
// the origin relative to the anchor of the last block tested (blocks of one object follow one
// another in a leaf, so it is seldom recomputed).
// Both are made only when a block is met: many rays meet none.
class LeafRay {
  public:
    explicit LeafRay(const Ray& r) : ray(r) {}

    const Ray& ray;

    const ShearRay& shear() {
        if (!shear_) shear_.emplace(ray.dir);
        return *shear_;
    }
    const float* local_origin(const WorldData& w, std::uint32_t a) {
        if (a != anchor_) {
            anchor_ = a;
            detail::local_origin(ray.origin, w.anchors[a], local_);
        }
        return local_;
    }

  private:
    std::optional<ShearRay> shear_;
    std::uint32_t anchor_ = 0xffffffffu;
    float local_[3];
};

// Walks the 4-wide BVH: visit(first, count, tmax) for every leaf whose box the ray enters
// before tmax, nearer boxes first; visit may shrink tmax, and returns true to stop.
template <class Visit>
void traverse(const Bvh4& bvh, const Ray& ray, double& tmax, Visit&& visit) {
    if (bvh.empty()) return;
    const BoxRay box_ray(ray);
    const Bvh4Node* nodes = bvh.nodes().data();
    struct Entry {
        std::uint32_t child;
        float tnear;
    };
    Entry stack[Bvh4::kStackSize];
    int top = 0;
    Entry current{0, 0.0f};
    for (;;) {
        if (Bvh4Node::is_leaf(current.child)) {
            if (current.child != Bvh4Node::kEmpty &&
                visit(Bvh4Node::leaf_first(current.child), Bvh4Node::leaf_count(current.child),
                      tmax)) {
                return;
            }
        } else {
            const Bvh4Node& node = nodes[current.child];
            __m128 tnear4;
            int mask = hit_children(node, box_ray, _mm_set1_ps(float_up(tmax)), tnear4);
            if (mask != 0) {
                alignas(16) float tn[4];
                _mm_store_ps(tn, tnear4);
                // The entered children, nearest first; the nearest is visited next and the
                // others wait on the stack, farthest deepest.
                Entry h[4];
                int n = 0;
                for (; mask != 0; mask &= mask - 1) {
                    const int i = __builtin_ctz(static_cast<unsigned>(mask));
                    const Entry e{node.child[i], tn[i]};
                    int j = n++;
                    for (; j > 0 && h[j - 1].tnear > e.tnear; --j)
                        h[j] = h[j - 1];
                    h[j] = e;
                }
                switch (n) {  // explicit stores: a loop here becomes a call to memcpy
                    case 4:
                        stack[top++] = h[3];
                        [[fallthrough]];
                    case 3:
                        stack[top++] = h[2];
                        [[fallthrough]];
                    case 2:
                        stack[top++] = h[1];
                        [[fallthrough]];
                    default:
                        break;
                }
                current = h[0];
                continue;
            }
        }
        // The next waiting entry the ray can still reach.
        do {
            if (top == 0) return;
            current = stack[--top];
        } while (current.tnear > float_up(tmax));
    }
}

// Whether hit (t, prim) comes before the best so far: the nearer, and of two at the same
// distance the one with the smaller primitive reference, so that the answer does not depend
// on the order in which the BVH offers them.
bool before(double t, PrimRef prim, const Hit& best, bool found) {
    return !found || t < best.t || (t == best.t && prim.bits < best.prim.bits);
}

}  // namespace

bool closest_hit(const WorldData& w, const Ray& ray, Hit& hit) {
    double tmax = std::numeric_limits<double>::infinity();
    bool found = false;
    auto offer = [&](double t, PrimRef prim, double b1 = 0, double b2 = 0) {
        if (!before(t, prim, hit, found)) return;
        hit = {t, prim, 1 - b1 - b2, b1, b2};
        tmax = t;
        found = true;
    };
    for (std::uint32_t i = 0; i < w.planes.size(); ++i) {
        double t;
        if (plane_hit(w.planes[i], ray.origin, ray.dir, t) && t > 0) {
            offer(t, PrimRef::make(PrimKind::plane, i));
        }
    }
    LeafRay leaf_ray(ray);
    traverse(w.bvh, ray, tmax, [&](std::uint32_t first, std::uint32_t count, double& t_max) {
        for (std::uint32_t i = first; i < first + count; ++i) {
            const PrimRef ref = w.items[i];
            double t;
            switch (ref.kind()) {
                case PrimKind::triangle: {
                    const Triangle4& block = w.triangle_blocks[ref.index()];
                    alignas(16) float ts[4], b1[4], b2[4];
                    int mask = intersect4(block, leaf_ray.local_origin(w, block.anchor),
                                          leaf_ray.shear(), float_up(t_max), ts, b1, b2);
                    for (; mask != 0; mask &= mask - 1) {
                        const int lane = __builtin_ctz(static_cast<unsigned>(mask));
                        offer(ts[lane], PrimRef::make(PrimKind::triangle, block.triangle[lane]),
                              b1[lane], b2[lane]);
                    }
                    break;
                }
                case PrimKind::sphere:
                    if (sphere_hit(w.spheres[ref.index()], ray, t_max, t)) offer(t, ref);
                    break;
                case PrimKind::polygon:
                    if (polygon_hit(w, w.polygons[ref.index()], ray, t_max, t)) offer(t, ref);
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
            const TriangleInfo& info = w.triangle_info[i];
            const Triangle4& block = w.triangle_blocks[info.slot / 4];
            const std::uint32_t lane = info.slot % 4;
            Vec3 v[3];  // relative to the anchor, exactly as the test saw them
            for (int k = 0; k < 3; ++k) {
                v[k] = {block.v[k][0][lane], block.v[k][1][lane], block.v[k][2][lane]};
            }
            const Vec3 e1 = hit.b1 * (v[1] - v[0]), e2 = hit.b2 * (v[2] - v[0]);
            const Vec3 local = v[0] + e1 + e2;
            s.point = w.anchors[block.anchor] + local;
            // The point's own rounding (double), and the rounding of a ray leaving it to the
            // single precision of the blocks: its origin must still be on the right side.
            s.error = gamma(kErrorTerms) * (abs(v[0]) + abs(e1) + abs(e2) + abs(s.point)) +
                      static_cast<double>(gamma_f(3)) * abs(local);
            s.normal = normalize(cross(v[1] - v[0], v[2] - v[0]));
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

// Crossings of one shadow ray, remembered per mesh so that a ray through the edge shared by
// two triangles (which the watertight test reports in both) counts as one crossing.
class CrossingLog {
  public:
    bool seen(std::uint32_t object, double t) {
        for (int i = 0; i < size_; ++i) {
            if (object_[i] == object && std::fabs(t_[i] - t) <= 1e-6 * t) return true;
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

// Calls cross(material, t, object, prim) for every crossing of item or plane `ref` by the
// ray in (0, tmax), until it returns false; returns false if it did.
template <class Cross>
bool crossings(const WorldData& w, PrimRef ref, LeafRay& leaf_ray, double tmax, Cross&& cross) {
    const Ray& ray = leaf_ray.ray;
    const std::uint32_t k = ref.index();
    double t;
    switch (ref.kind()) {
        case PrimKind::triangle: {
            const Triangle4& block = w.triangle_blocks[k];
            alignas(16) float ts[4], b1[4], b2[4];
            int mask = intersect4(block, leaf_ray.local_origin(w, block.anchor), leaf_ray.shear(),
                                  static_cast<float>(tmax), ts, b1, b2);
            for (; mask != 0; mask &= mask - 1) {
                const int lane = __builtin_ctz(static_cast<unsigned>(mask));
                if (!(ts[lane] < tmax)) continue;
                const TriangleInfo& info = w.triangle_info[block.triangle[lane]];
                if (!cross(info.material, ts[lane], info.object, ref)) return false;
            }
            return true;
        }
        case PrimKind::sphere: {
            double t0, t1;
            if (!sphere_roots(w.spheres[k], ray.origin, ray.dir, t0, t1)) return true;
            const std::uint32_t m = w.sphere_material[k];
            if (t0 > 0 && t0 < tmax && !cross(m, t0, kNoObject, ref)) return false;
            return !(t1 > 0 && t1 < tmax) || cross(m, t1, kNoObject, ref);
        }
        case PrimKind::polygon:
            return !(polygon_hit(w, w.polygons[k], ray, tmax, t) && t < tmax) ||
                   cross(w.polygon_material[k], t, kNoObject, ref);
        case PrimKind::plane:
            return !(plane_hit(w.planes[k], ray.origin, ray.dir, t) && t > 0 && t < tmax) ||
                   cross(w.plane_material[k], t, kNoObject, ref);
    }
    return true;
}

// Calls crossings() for every plane and every item the ray may cross before tmax.
template <class Cross>
void all_crossings(const WorldData& w, LeafRay& leaf_ray, double tmax, Cross&& cross) {
    const Ray& ray = leaf_ray.ray;
    for (std::uint32_t i = 0; i < w.planes.size(); ++i) {
        if (!crossings(w, PrimRef::make(PrimKind::plane, i), leaf_ray, tmax, cross)) return;
    }
    double t_limit = tmax;
    traverse(w.bvh, ray, t_limit, [&](std::uint32_t first, std::uint32_t count, double&) {
        for (std::uint32_t i = first; i < first + count; ++i) {
            if (!crossings(w, w.items[i], leaf_ray, tmax, cross)) return true;
        }
        return false;
    });
}

}  // namespace

bool occluded(const WorldData& w, const Ray& ray, double tmax) {
    bool hit = false;
    LeafRay leaf_ray(ray);
    all_crossings(w, leaf_ray, tmax, [&](std::uint32_t, double, std::uint32_t, PrimRef) {
        hit = true;
        return false;
    });
    return hit;
}

Color transmittance(const WorldData& w, const Ray& ray, double tmax, BlockerHint& hint) {
    LeafRay leaf_ray(ray);
    if (hint.valid) {
        const bool clear =
            crossings(w, hint.blocker, leaf_ray, tmax,
                      [](std::uint32_t, double, std::uint32_t, PrimRef) { return false; });
        if (!clear) return {0, 0, 0};
    }
    Color factor{1, 1, 1};
    CrossingLog log;
    all_crossings(w, leaf_ray, tmax,
                  [&](std::uint32_t material, double t, std::uint32_t object, PrimRef prim) {
                      const Material& m = w.materials[material];
                      if (m.transparency == 0) {
                          factor = {0, 0, 0};
                          hint = {true, prim};
                          return false;
                      }
                      if (object != kNoObject && log.seen(object, t)) return true;
                      factor =
                          factor * (m.transparency * surface_color(m, ray.origin + t * ray.dir));
                      return max_component(factor) > 0;
                  });
    return factor;
}

}  // namespace tessera::detail
