#include "trace/shading.h"

#include <algorithm>
#include <cmath>

#include "core/portable_math.h"
#include "trace/hash.h"
#include "trace/intersect.h"
#include "trace/pattern.h"
#include "trace/refraction.h"
#include "trace/sampler.h"
#include "trace/terminator.h"
#include "trace/texture_color.h"
#include "world/bundle_cull.h"

namespace tessera::detail {
namespace {

// Branch labels for the keys of child rays and light sample patterns.
enum : std::uint64_t { kReflected = 1, kRefracted = 2, kLightBase = 16 };

// The `samples` points of a light (pattern label `label`) for the camera sample `key` names:
// its share of its batch's pattern (SampleKey). Past 2^32 points in a pattern, which no
// render reaches in practice, each camera sample takes a pattern of its own.
void light_pattern(SamplerKind sampler, const SampleKey& key, std::uint64_t label,
                   std::uint32_t samples, Point2* out) {
    const bool sobol = sampler == SamplerKind::sobol;
    const std::uint64_t pattern = hash(key.path, label, key.batch);
    const std::uint64_t total =
        sobol ? (std::uint64_t{key.index} + 1) * samples : std::uint64_t{key.count} * samples;
    if (total > 0xffffffffull) {
        sample_pattern(sampler, hash(pattern, key.index), samples, out);
        return;
    }
    // A grid pattern's share goes by a shuffled index: taken in order, the camera samples of
    // one row of the camera's grid would take the light's samples from the same few rows of
    // its grid, and the two would vary together (a scrambled Sobol' index is shuffled already).
    const std::uint32_t share = sobol ? key.index : permute(key.index, key.count, pattern);
    sample_range(sampler, pattern, share * samples, samples, static_cast<std::uint32_t>(total),
                 out);
}

// The shadow ray from `from` toward `target`, with its limit and its cosine with the normal
// `n` of the surface `s`; false (and nothing written) when the surface faces away from it.
[[gnu::always_inline]] inline bool shadow_ray(const Vec3& target, const Surface& s, const Vec3& n,
                                              const RayOrigins& from, Ray& ray, double& tmax,
                                              double& n_dot_l) {
    const Vec3 to_light = target - s.point;
    const double distance = length(to_light);
    if (!(distance > 0)) return false;
    const Vec3 l = to_light / distance;
    const double cos = dot(n, l);
    if (cos <= 0) return false;  // the light is behind the surface: no shadow ray
    const Vec3& origin = from.origin(l);
    ray = {origin, l};
    tmax = length(target - origin);
    n_dot_l = cos;
    return true;
}

// The Lambert and Phong terms of one light sample in direction `l` (cosine `n_dot_l` with
// the normal `n`) of a surface of material `m` and colour `c` seen from `view`.
[[gnu::always_inline]] inline Color light_term(const Material& m, const Color& c, const Vec3& n,
                                               const Vec3& view, const Vec3& l, double n_dot_l) {
    Color term = m.diffuse * n_dot_l * c;
    if (m.specular > 0) {
        const Vec3 r = 2 * n_dot_l * n - l;  // l mirrored about n
        const double r_dot_v = dot(r, view);
        if (r_dot_v > 0) {
            const double highlight = m.specular * portable_pow(r_dot_v, m.shininess);
            term += Color{highlight, highlight, highlight};
        }
    }
    return term;
}

}  // namespace

bool block_shadow_packets_pay(const WorldData& w) {
    return packets_pay(w.bvh) && w.item_bounds.empty() &&
           2 * w.triangle_blocks.size() >= w.items.size() && !w.lights.empty() &&
           std::none_of(w.lights.begin(), w.lights.end(),
                        [](const LightSource& l) { return l.area; });
}

Tracer::Tracer(const WorldData& world, RenderStats& stats, const std::atomic<bool>* cancel)
    : world_(world),
      stats_(stats),
      hints_(world.lights.size()),
      block_shadow_packets_(block_shadow_packets_pay(world)),
      cancel_(cancel),
      interval_(static_cast<int>(
          std::max<std::size_t>(1, kCancelInterval / (1 + world.planes.size() / 32)))) {
    std::uint32_t most = 1, most_probes = 0;
    std::uint64_t point_cost = 0;
    for (const LightSource& l : world.lights) {
        point_cost += l.samples;
        most = std::max(most, l.samples);
        most_probes = std::max(most_probes, l.probe_side * l.probe_side);
    }
    point_cost_ = static_cast<int>(std::min<std::uint64_t>(point_cost, kCancelInterval));
    probe_rays_.resize(most_probes);
    probe_tmax_.resize(most_probes);
    probe_shadow_.resize(most_probes);
    light_points_.resize(most);
    shadow_rays_.resize(most);
    shadow_tmax_.resize(most);
    shadow_n_dot_l_.resize(most);
    shadow_.resize(most);
}

bool Tracer::stop_now() {
    if (!stopped_) stopped_ = cancel_ && cancel_->load(std::memory_order_relaxed);
    countdown_ = stopped_ ? 0 : interval_;
    return stopped_;
}

Color Tracer::trace_camera(const Ray& ray, const SampleKey& key) {
    Hit hit;
    return shade_camera(ray, closest_hit(world_, ray, hit) ? &hit : nullptr, key);
}

Color Tracer::shade_camera(const Ray& ray, const Hit* hit, const SampleKey& key) {
    ++stats_.camera_rays;
    if (!hit) return world_.settings.background;
    ++stats_.camera_hits;
    return shade(ray, surface_at(world_, ray, *hit), 0, 1.0, key);
}

void Tracer::shade_camera(const Ray* rays, const Hit* const* hits, const SampleKey* keys, int count,
                          Color* out, std::uint64_t* traced) {
    if (!block_shadow_packets_) {
        for (int i = 0; i < count; ++i) {
            const std::uint64_t before = stats_.rays();
            out[i] = shade_camera(rays[i], hits[i], keys[i]);
            traced[i] = stats_.rays() - before;
        }
        return;
    }
    // The hits' surfaces, then the lights in order over the whole block (a pixel's sum runs
    // in the order direct() runs it), then each hit's reflection and refraction. Every light
    // is a point light, and this world keeps no item boxes for culls (no slack to work out).
    Surface surfaces[kPacketSize];
    Frame frames[kPacketSize];
    RayOrigins from[kPacketSize];
    Color direct_sum[kPacketSize];
    int lit[kPacketSize], n_lit = 0;
    for (int i = 0; i < count; ++i) {
        ++stats_.camera_rays;
        traced[i] = 1;
        if (!hits[i]) continue;
        ++stats_.camera_hits;
        surfaces[i] = surface_at(world_, rays[i], *hits[i]);
        frames[i] = frame(rays[i], surfaces[i]);
        if (!frames[i].lit) continue;
        from[i] = RayOrigins(shadow_surface(world_, surfaces[i], frames[i].view));
        direct_sum[i] = {};
        lit[n_lit++] = i;
    }
    Ray block_rays[kPacketSize];
    double block_tmax[kPacketSize], block_n_dot_l[kPacketSize];
    Color block_shadow[kPacketSize];
    int owner[kPacketSize];
    // Counted toward the cancel flag's next read, with no branch here (as in direct()).
    countdown_ -= n_lit * point_cost_;
    for (std::size_t li = 0; li < world_.lights.size(); ++li) {
        const LightSource& light = world_.lights[li];
        int n_rays = 0;
        for (int k = 0; k < n_lit; ++k) {
            const int i = lit[k];
            if (shadow_ray(light.position, surfaces[i], frames[i].normal, from[i],
                           block_rays[n_rays], block_tmax[n_rays], block_n_dot_l[n_rays])) {
                owner[n_rays++] = i;
                ++traced[i];
            }
        }
        stats_.shadow_rays += static_cast<std::uint64_t>(n_rays);
        shadow_factors(block_rays, block_tmax, n_rays, hints_[li], block_shadow);
        for (int k = 0; k < n_rays; ++k) {
            if (max_component(block_shadow[k]) <= 0) continue;
            const Frame& f = frames[owner[k]];
            direct_sum[owner[k]] += block_shadow[k] * light.power *
                                    light_term(*f.material, f.color, f.normal, f.view,
                                               block_rays[k].dir, block_n_dot_l[k]);
        }
    }
    for (int i = 0; i < count; ++i) {
        if (!hits[i]) {
            out[i] = world_.settings.background;
            continue;
        }
        const std::uint64_t before = stats_.rays();
        Color color = world_.ambient * frames[i].color;
        if (frames[i].lit) color += direct_sum[i];
        out[i] = bounce(rays[i], surfaces[i], frames[i], 0, 1.0, keys[i], color);
        traced[i] += stats_.rays() - before;
    }
}

Color Tracer::trace(const Ray& ray, const Surface& from, int depth, double weight,
                    const SampleKey& key) {
    // Once cancelled, every ray returns at once: a tree of 2^depth rays unwinds in `depth`
    // steps.
    if (stop_after(1)) return world_.settings.background;
    Hit hit;
    // A ray into a sphere (refracted into glass, reflected inside it) tests only the sphere,
    // what its box touches and the planes, instead of walking the BVH: whitted.json at
    // 1920x1080 4% faster (the same answers, bundle_cull.h).
    const bool found = from.sphere_item != Surface::kNoSurfaceItem && dot(ray.dir, from.normal) < 0
                           ? closest_hit_from_inside(world_, ray, from.sphere_item, hit)
                           : closest_hit(world_, ray, hit);
    if (!found) return world_.settings.background;
    return shade(ray, surface_at(world_, ray, hit), depth, weight, key);
}

inline Tracer::Frame Tracer::frame(const Ray& ray, const Surface& s) const {
    const Material& m = world_.materials[s.material];
    // The ray meets the back of the surface: the inside of a sphere, the clockwise side of a
    // polygon or triangle. Normals are turned toward the ray for shading.
    const bool from_back = dot(ray.dir, s.normal) > 0;
    Color color = surface_color(m, s.point);
    if (!world_.textures.empty()) color = color * texture_color(world_, s);
    return {&m,
            color,
            from_back,
            from_back ? -s.normal : s.normal,
            from_back ? -s.shading_normal : s.shading_normal,
            -ray.dir,
            m.diffuse > 0 || m.specular > 0};
}

Color Tracer::shade(const Ray& ray, const Surface& s, int depth, double weight,
                    const SampleKey& key) {
    const Frame f = frame(ray, s);
    Color color = world_.ambient * f.color;
    if (f.lit) color += direct(s, f.normal, f.view, *f.material, f.color, key);
    return bounce(ray, s, f, depth, weight, key, color);
}

inline Color Tracer::bounce(const Ray& ray, const Surface& s, const Frame& f, int depth,
                            double weight, const SampleKey& key, Color color) {
    if (depth >= world_.settings.max_depth) return color;
    const Material& m = *f.material;
    // An interpolated normal can face away from the viewer at a grazing silhouette; the
    // mirror and refraction directions then come from the geometric normal.
    const Vec3 n = dot(f.normal, f.view) <= 0 ? f.facing : f.normal;
    const double cos_i = dot(n, f.view);
    const double min_weight = world_.settings.min_weight;
    double reflectivity = m.reflectivity;
    if (m.transparency > 0) {
        // Snell's law with the ratio of the indices; leaving an object means going into 1.
        const double eta = f.from_back ? m.ior : 1.0 / m.ior;
        const std::optional<Vec3> refracted = refract(ray.dir, n, eta);
        if (!refracted) {
            reflectivity += m.transparency;  // total internal reflection keeps the energy
        } else if (weight * m.transparency >= min_weight) {
            const Vec3 dir = *refracted;
            ++stats_.refraction_rays;
            color += m.transparency * trace({offset_origin(s, dir), dir}, s, depth + 1,
                                            weight * m.transparency, key.child(kRefracted));
        }
    }
    // Under the SPD procedure a transparent surface reflects even with a reflectivity of 0
    // (its rule 8; min_weight is 0 there): the ray is counted and traced, its colour weighs 0.
    const bool spd_reflects = world_.settings.spd_rays && m.transparency > 0;
    if ((reflectivity > 0 || spd_reflects) && weight * reflectivity >= min_weight) {
        const Vec3 dir = normalize(ray.dir + 2 * cos_i * n);
        ++stats_.reflection_rays;
        color += reflectivity * trace({offset_origin(s, dir), dir}, s, depth + 1,
                                      weight * reflectivity, key.child(kReflected));
    }
    return color;
}

Color Tracer::direct(const Surface& s, const Vec3& n, const Vec3& view, const Material& m,
                     const Color& c, const SampleKey& key) {
    Color sum;
    const SamplerKind sampler = world_.settings.sampler;
    // Shadow rays of a smooth-shaded triangle leave the smooth surface its vertex normals
    // describe, not the flat triangle: from the flat one, a light the shading normal still
    // faces is hidden by the neighbouring triangles near the terminator (terminator.h). The
    // shading itself stays at s.point; elsewhere `from` is s.
    const RayOrigins from(shadow_surface(world_, s, view));
    // How far the rays' origins lie from the point they are aimed from: what the culls of a
    // small world allow for (two square roots a point, wasted on a world without them).
    const double slack = world_.item_bounds.empty() ? 0 : from.spread(s.point);
    // The lights' loops, patterns and shadow rays count at once toward the cancel flag's next
    // read, traced or not. Not read here: a branch out of this loop made whitted.json at
    // 1920x1080 4% slower.
    countdown_ -= point_cost_;
    for (std::size_t li = 0; li < world_.lights.size(); ++li) {
        const LightSource& light = world_.lights[li];
        if (light.area) {
            light_pattern(sampler, key, kLightBase + li, light.samples, light_points_.data());
        }
        // The shadow rays of this light's samples that face the surface...
        int count = 0;
        for (std::uint32_t k = 0; k < light.samples; ++k) {
            Vec3 target = light.position;
            if (light.area) {
                const Point2 uv = light_points_[k];
                target = light.position + uv.x * light.edge_u + uv.y * light.edge_v;
            }
            count += shadow_ray(target, s, n, from, shadow_rays_[count], shadow_tmax_[count],
                                shadow_n_dot_l_[count]);
        }
        // ...traced, unless an adaptive light's probes all agree: the point is fully lit or
        // fully hidden (or behind the same transparent surfaces), and every sample takes
        // their value with its own cosine...
        Color agreed;
        // (Probes pay only where they are fewer than the samples.)
        if (count > 0 && light.probe_side > 0 &&
            light.probe_side * light.probe_side < light.samples &&
            probes_agree(s, from, n, light, hints_[li], agreed)) {
            std::fill_n(shadow_.begin(), count, agreed);
        } else {
            stats_.shadow_rays += static_cast<std::uint64_t>(count);
            if (candidate_items(li, s.point, slack, count)) {
                for (int i = 0; i < count; ++i) {
                    shadow_[i] = transmittance(world_, shadow_rays_[i], shadow_tmax_[i], hints_[li],
                                               culled_.item, culled_.count);
                }
            } else {
                shadow_factors(shadow_rays_.data(), shadow_tmax_.data(), count, hints_[li],
                               shadow_.data());
            }
        }
        // ...and summed in the order of the samples.
        for (int i = 0; i < count; ++i) {
            if (max_component(shadow_[i]) <= 0) continue;
            sum += shadow_[i] * light.power *
                   light_term(m, c, n, view, shadow_rays_[i].dir, shadow_n_dot_l_[i]);
        }
    }
    return sum;
}

bool Tracer::candidate_items(std::size_t li, const Vec3& point, double slack, int count) {
    const LightSource& light = world_.lights[li];
    // Many rays from one point to an area light: the items of the pyramid they span.
    if (light.area) {
        return count >= kCullMinRays && items_toward_light(world_, point, slack, light, culled_);
    }
    // A point light: the items of the point's cell of its light buffer.
    std::uint64_t mask;
    if (count == 0 || !world_.light_buffers[li].candidates(point, slack, mask)) return false;
    items_of(mask, culled_);
    return true;
}

void Tracer::shadow_factors(const Ray* rays, const double* tmax, int count, BlockerHint& hint,
                            Color* out) {
    for (int first = 0; first < count; first += kPacketSize) {
        const int n_rays = std::min(kPacketSize, count - first);
        // Cancelled: the factors left are as meaningless as the colour they go into.
        if (first > 0 && (first & kCheckEvery) == 0 && stop_now()) return;
        if (n_rays == 1) {
            out[first] = transmittance(world_, rays[first], tmax[first], hint);
        } else {
            transmittance(world_, rays + first, tmax + first, n_rays, hint, out + first);
        }
    }
}

bool Tracer::probes_agree(const Surface& s, const RayOrigins& from, const Vec3& n,
                          const LightSource& light, BlockerHint& hint, Color& agreed) {
    // A grid over the light with its corners on the light's corners, as POV-Ray's adaptive
    // area lights start: a blocker that hides part of the light but none of the probes goes
    // unseen, which is what a higher level buys down.
    const std::uint32_t side = light.probe_side;
    const double step = 1.0 / (side - 1);
    int count = 0;
    for (std::uint32_t j = 0; j < side; ++j) {
        for (std::uint32_t i = 0; i < side; ++i) {
            const Vec3 target =
                light.position + (i * step) * light.edge_u + (j * step) * light.edge_v;
            const Vec3 to_light = target - s.point;
            const double distance = length(to_light);
            if (!(distance > 0)) return false;
            const Vec3 l = to_light / distance;
            // Part of the light behind the surface: the samples are cut by the horizon, not
            // by blockers, and need their own rays.
            if (dot(n, l) <= 0) return false;
            const Vec3& origin = from.origin(l);  // as the samples' rays start
            probe_rays_[count] = {origin, l};
            probe_tmax_[count] = length(target - origin);
            ++count;
        }
    }
    stats_.shadow_rays += static_cast<std::uint64_t>(count);
    shadow_factors(probe_rays_.data(), probe_tmax_.data(), count, hint, probe_shadow_.data());
    agreed = probe_shadow_[0];
    return std::all_of(probe_shadow_.begin() + 1, probe_shadow_.begin() + count,
                       [&](const Color& c) { return c == agreed; });
}

}  // namespace tessera::detail
