#include "trace/intersect.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "core/unit_vector.h"
#include "trace/pattern.h"
#include "trace/traversal.h"
#include "world/bundle_cull.h"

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

// Whether hit (t, prim) comes before the best so far: the nearer, and of two at the same
// distance the one with the smaller primitive reference, so that the answer does not depend
// on the order in which the BVH offers them.
bool before(double t, PrimRef prim, const Hit& best, bool found) {
    return !found || t < best.t || (t == best.t && prim.bits < best.prim.bits);
}

// The search for one ray's closest hit: the planes first, then whatever leaves the traversal
// offers, in any order. The single-ray and the packet traversals share it.
class ClosestSearch {
  public:
    ClosestSearch(const WorldData& w, const Ray& ray) : w_(w), leaf_ray_(ray) {
        for (std::uint32_t i = 0; i < w.planes.size(); ++i) {
            double t;
            if (plane_hit(w.planes[i], ray.origin, ray.dir, t) && t > 0) {
                offer(t, PrimRef::make(PrimKind::plane, i));
            }
        }
    }

    double tmax = std::numeric_limits<double>::infinity();
    Hit hit;
    bool found = false;

    void visit_leaf(std::uint32_t first, std::uint32_t count) {
        const Ray& ray = leaf_ray_.ray;
        for (std::uint32_t i = first; i < first + count; ++i) {
            const PrimRef ref = w_.items[i];
            double t;
            switch (ref.kind()) {
                case PrimKind::triangle: {
                    const Triangle4& block = w_.triangle_blocks[ref.index()];
                    alignas(16) float ts[4], b1[4], b2[4];
                    const float* o = leaf_ray_.local_origin(w_, block);
                    int mask = intersect4(block, o, leaf_ray_.shear(),
                                          leaf_ray_.local_limit_up(tmax), ts, b1, b2);
                    for (; mask != 0; mask &= mask - 1) {
                        const int lane = __builtin_ctz(static_cast<unsigned>(mask));
                        offer(leaf_ray_.to_ray(ts[lane]),
                              PrimRef::make(PrimKind::triangle, block.triangle[lane]), b1[lane],
                              b2[lane]);
                    }
                    break;
                }
                case PrimKind::sphere:
                    if (sphere_hit(w_.spheres[ref.index()], ray, tmax, t)) offer(t, ref);
                    break;
                case PrimKind::polygon:
                    if (polygon_hit(w_, w_.polygons[ref.index()], ray, tmax, t)) offer(t, ref);
                    break;
                case PrimKind::plane:  // planes are not BVH items
                    break;
            }
        }
    }

    // A hit found outside the leaves (closest_hit_from_inside tests its sphere first).
    void offer(double t, PrimRef prim, double b1 = 0, double b2 = 0) {
        if (!before(t, prim, hit, found)) return;
        hit = {t, prim, 1 - b1 - b2, b1, b2};
        tmax = t;
        found = true;
    }

  private:
    const WorldData& w_;
    LeafRay leaf_ray_;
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
            const float* o = leaf_ray.local_origin(w, block);
            int mask = intersect4(block, o, leaf_ray.shear(), leaf_ray.local_limit_nearest(tmax),
                                  ts, b1, b2);
            for (; mask != 0; mask &= mask - 1) {
                const int lane = __builtin_ctz(static_cast<unsigned>(mask));
                const double t_hit = leaf_ray.to_ray(ts[lane]);
                if (!(t_hit < tmax)) continue;
                const TriangleInfo& info = w.triangle_info[block.triangle[lane]];
                if (!cross(info.material, t_hit, info.object, ref)) return false;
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

// Whether anything at all lies on a ray before tmax: the planes first, then the leaves.
class OcclusionSearch {
  public:
    OcclusionSearch(const WorldData& w, const Ray& ray, double limit)
        : tmax(limit), w_(w), leaf_ray_(ray) {
        for (std::uint32_t i = 0; i < w.planes.size() && !occluded; ++i) {
            occluded = !crossings(w, PrimRef::make(PrimKind::plane, i), leaf_ray_, tmax, any);
        }
    }

    double tmax;
    bool occluded = false;

    bool done() const { return occluded; }

    void visit_leaf(std::uint32_t first, std::uint32_t count) {
        for (std::uint32_t i = first; i < first + count && !occluded; ++i) {
            const PrimRef ref = w_.items[i];
            if (ref.kind() == PrimKind::triangle) {
                // Whether any lane hits before the limit is all that is asked: no division.
                const Triangle4& block = w_.triangle_blocks[ref.index()];
                const float* o = leaf_ray_.local_origin(w_, block);
                occluded = intersect4(block, o, leaf_ray_.shear(), leaf_ray_.local_limit_down(tmax),
                                      nullptr, nullptr, nullptr) != 0;
            } else {
                occluded = !crossings(w_, ref, leaf_ray_, tmax, any);
            }
        }
    }

  private:
    static bool any(std::uint32_t, double, std::uint32_t, PrimRef) { return false; }

    const WorldData& w_;
    LeafRay leaf_ray_;
};

// What light gets through along a shadow ray: the crossings of transparent surfaces are
// collected, then multiplied in order of distance, so that the product (rounding included)
// is the same whatever order the traversal finds them in; an opaque one ends the search.
class TransmittanceSearch {
  public:
    TransmittanceSearch(const WorldData& w, const Ray& ray, double limit, BlockerHint& hint)
        : tmax(limit), w_(w), leaf_ray_(ray), hint_(hint) {
        if (hint.valid) {
            blocked_ =
                !crossings(w, hint.blocker, leaf_ray_, tmax,
                           [](std::uint32_t, double, std::uint32_t, PrimRef) { return false; });
        }
        for (std::uint32_t i = 0; i < w.planes.size() && !blocked_; ++i) {
            const PrimRef plane = PrimRef::make(PrimKind::plane, i);
            crossings(w, plane, leaf_ray_, tmax,
                      [this](std::uint32_t material, double t, std::uint32_t object, PrimRef item) {
                          return collect(material, t, object, item);
                      });
        }
    }

    double tmax;

    bool done() const { return blocked_; }

    void visit_leaf(std::uint32_t first, std::uint32_t count) {
        for (std::uint32_t i = first; i < first + count && !blocked_; ++i) {
            crossings(w_, w_.items[i], leaf_ray_, tmax,
                      [this](std::uint32_t material, double t, std::uint32_t object, PrimRef item) {
                          return collect(material, t, object, item);
                      });
        }
    }

    // The shadow factor: the product of transparency times surface colour over the
    // crossings, nearest first; a crossing of a mesh at the distance of the one before it (a
    // ray through an edge, reported by both triangles) counts once.
    Color factor() {
        if (blocked_) return {0, 0, 0};
        if (count_ == 0) return {1, 1, 1};
        Crossing* c = list();
        std::sort(c, c + count_, [](const Crossing& a, const Crossing& b) {
            return a.t < b.t || (a.t == b.t && a.prim < b.prim);
        });
        Color f{1, 1, 1};
        for (std::size_t i = 0; i < count_; ++i) {
            if (i > 0 && c[i].object != kNoObject && c[i].object == c[i - 1].object &&
                c[i].t - c[i - 1].t <= 1e-6 * c[i].t) {
                continue;
            }
            const Material& m = w_.materials[c[i].material];
            f = f * (m.transparency *
                     surface_color(m, leaf_ray_.ray.origin + c[i].t * leaf_ray_.ray.dir));
        }
        return f;
    }

  private:
    struct Crossing {
        double t;
        std::uint32_t prim, object, material;
    };

    bool collect(std::uint32_t material, double t, std::uint32_t object, PrimRef item) {
        if (w_.materials[material].transparency == 0) {
            blocked_ = true;
            hint_ = {true, item};
            return false;
        }
        // A few crossings live in place; a ray through many transparent surfaces spills.
        const Crossing crossing{t, item.bits, object, material};
        if (count_ < kInPlace) {
            in_place_[count_] = crossing;
        } else {
            if (count_ == kInPlace) spilled_.assign(in_place_, in_place_ + kInPlace);
            spilled_.push_back(crossing);
        }
        ++count_;
        return true;
    }
    Crossing* list() { return count_ <= kInPlace ? in_place_ : spilled_.data(); }

    const WorldData& w_;
    LeafRay leaf_ray_;
    BlockerHint& hint_;
    bool blocked_ = false;
    static constexpr std::size_t kInPlace = 8;
    Crossing in_place_[kInPlace];
    std::size_t count_ = 0;
    std::vector<Crossing> spilled_;
};

// `count` rays, each with its own Search (make(slot, i) builds ray i's in `slot`), walked as
// one packet by walk(searches) where packets pay on this BVH, each search then handed to
// answer(i, search); otherwise, or where walk() finds the rays not coherent enough for its
// packet (it returns false, having walked nothing), each ray alone, alone(i).
template <class Search, class Make, class Walk, class Answer, class Alone>
void packet_or_alone(const WorldData& w, int count, Make&& make, Walk&& walk, Answer&& answer,
                     Alone&& alone) {
    if (packets_pay(w.bvh)) {
        std::optional<Search> searches[kPacketSize];
        Search* search[kPacketSize];
        for (int i = 0; i < count; ++i)
            search[i] = &make(searches[i], i);
        if (walk(search)) {
            for (int i = 0; i < count; ++i)
                answer(i, *search[i]);
            return;
        }
    }
    for (int i = 0; i < count; ++i)
        alone(i);
}

}  // namespace

bool closest_hit(const WorldData& w, const Ray& ray, Hit& hit) {
    ClosestSearch search(w, ray);
    traverse(w.bvh, ray, search.tmax, [&](std::uint32_t first, std::uint32_t count, double&) {
        search.visit_leaf(first, count);
        return false;
    });
    hit = search.hit;
    return search.found;
}

bool closest_hit_from_inside(const WorldData& w, const Ray& ray, std::uint32_t sphere_item,
                             Hit& hit) {
    // The ray must start in the sphere's box and meet the sphere (bundle_cull.h,
    // item_neighbourhoods); then the planes, the sphere and its neighbours are all it can
    // meet first.
    double t;
    if (!in_item_box(w, sphere_item, ray.origin) ||
        !sphere_hit(w.spheres[w.items[sphere_item].index()], ray,
                    std::numeric_limits<double>::infinity(), t)) {
        return closest_hit(w, ray, hit);
    }
    // The sphere's hit is the one its leaf test would offer; the other neighbours are tested.
    ClosestSearch search(w, ray);
    search.offer(t, w.items[sphere_item]);
    const std::uint64_t others =
        w.item_neighbours[sphere_item] & ~(std::uint64_t{1} << sphere_item);
    for (std::uint64_t mask = others; mask != 0; mask &= mask - 1)
        search.visit_leaf(static_cast<std::uint32_t>(__builtin_ctzll(mask)), 1);
    hit = search.hit;
    return search.found;
}

void closest_hits(const WorldData& w, const Ray* rays, int count, Hit* hits, bool* found) {
    // Rays from one origin on a small world (a block's camera rays): the items of their
    // pyramid only.
    ItemList items;
    if (count >= kCullMinRays && items_along(w, rays, count, items)) {
        for (int i = 0; i < count; ++i) {
            ClosestSearch search(w, rays[i]);
            for (std::size_t k = 0; k < items.count; ++k)
                search.visit_leaf(items.item[k], 1);
            hits[i] = search.hit;
            found[i] = search.found;
        }
        return;
    }
    packet_or_alone<ClosestSearch>(
        w, count,
        [&](std::optional<ClosestSearch>& slot, int i) -> ClosestSearch& {
            return slot.emplace(w, rays[i]);
        },
        [&](ClosestSearch* const* search) { return traverse_packet(w.bvh, rays, search, count); },
        [&](int i, const ClosestSearch& search) {
            hits[i] = search.hit;
            found[i] = search.found;
        },
        [&](int i) { found[i] = closest_hit(w, rays[i], hits[i]); });
}

bool occluded(const WorldData& w, const Ray& ray, double tmax) {
    OcclusionSearch search(w, ray, tmax);
    if (search.occluded) return true;
    traverse_any(w.bvh, ray, search.tmax, [&](std::uint32_t first, std::uint32_t count) {
        search.visit_leaf(first, count);
        return search.occluded;
    });
    return search.occluded;
}

void occluded(const WorldData& w, const Ray* rays, const double* tmax, int count, bool* out) {
    packet_or_alone<OcclusionSearch>(
        w, count,
        [&](std::optional<OcclusionSearch>& slot, int i) -> OcclusionSearch& {
            return slot.emplace(w, rays[i], tmax[i]);
        },
        [&](OcclusionSearch* const* search) {
            traverse_packet_any(w.bvh, rays, tmax, search, count);
            return true;
        },
        [&](int i, const OcclusionSearch& search) { out[i] = search.occluded; },
        [&](int i) { out[i] = occluded(w, rays[i], tmax[i]); });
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
            // Relative to the anchor, exactly as the test saw them (in world units: scaling
            // by a power of two is exact).
            const double unit = block_unit(block.exponent);
            Vec3 v[3];
            for (int k = 0; k < 3; ++k) {
                v[k] = Vec3{block.v[k][0][lane], block.v[k][1][lane], block.v[k][2][lane]} * unit;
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
                const std::array<Vec3, 3> n = w.corner_normals(info.normals);
                const Vec3 interpolated = hit.b0 * n[0] + hit.b1 * n[1] + hit.b2 * n[2];
                const double len = length(interpolated);
                if (len > 0) s.shading_normal = interpolated / len;
            }
            s.material = info.material;
            s.triangle = i;
            s.b1 = hit.b1;
            s.b2 = hit.b2;
            break;
        }
        case PrimKind::sphere: {
            const SphereShape& sphere = w.spheres[i];
            s.normal = unit_vector(along - sphere.center);  // a sphere of any size
            const Vec3 radial = sphere.radius * s.normal;
            s.point = sphere.center + radial;
            s.error = gamma(kErrorTerms) * (abs(radial) + abs(s.point));
            s.shading_normal = s.normal;
            s.material = w.sphere_material[i];
            if (!w.sphere_item.empty()) s.sphere_item = w.sphere_item[i];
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

Color transmittance(const WorldData& w, const Ray& ray, double tmax, BlockerHint& hint) {
    TransmittanceSearch search(w, ray, tmax, hint);
    if (!search.done()) {
        // Any order: the crossings are sorted before they are multiplied.
        traverse_any(w.bvh, ray, search.tmax, [&](std::uint32_t first, std::uint32_t count) {
            search.visit_leaf(first, count);
            return search.done();
        });
    }
    return search.factor();
}

Color transmittance(const WorldData& w, const Ray& ray, double tmax, BlockerHint& hint,
                    const std::uint32_t* items, std::size_t count) {
    // The last blocker is worth a test first only if it may lie on this ray at all.
    if (hint.valid && std::none_of(items, items + count, [&](std::uint32_t i) {
            return w.items[i].bits == hint.blocker.bits;
        })) {
        hint.valid = false;
    }
    TransmittanceSearch search(w, ray, tmax, hint);
    for (std::size_t k = 0; k < count && !search.done(); ++k)
        search.visit_leaf(items[k], 1);
    return search.factor();
}

void transmittance(const WorldData& w, const Ray* rays, const double* tmax, int count,
                   BlockerHint& hint, Color* out) {
    packet_or_alone<TransmittanceSearch>(
        w, count,
        [&](std::optional<TransmittanceSearch>& slot, int i) -> TransmittanceSearch& {
            return slot.emplace(w, rays[i], tmax[i], hint);
        },
        [&](TransmittanceSearch* const* search) {
            traverse_packet_any(w.bvh, rays, tmax, search, count);
            return true;
        },
        [&](int i, TransmittanceSearch& search) { out[i] = search.factor(); },
        [&](int i) { out[i] = transmittance(w, rays[i], tmax[i], hint); });
}

}  // namespace tessera::detail
