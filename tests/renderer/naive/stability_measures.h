// The measurements of the torture suite, one function per failure mode, each measuring the
// textbook method (naive_methods.h) and Tessera's on the very same rays or scenes. The tests
// (tests/renderer/trace/stability_test.cpp) run them small and assert Tessera's side;
// bench/stability runs them large and prints the table. Neither side is tuned: the naive
// methods are in their most favourable form, and Tessera's side goes through the renderer's
// own queries (closest_hit, surface_at, transmittance) or render() itself.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "icosphere.h"
#include "naive_methods.h"
#include "offset_tracer.h"
#include "scene/mesh_transform.h"
#include "scene_transform.h"
#include "tessera/error.h"
#include "tessera/image.h"
#include "tessera/render.h"
#include "tessera/validate.h"
#include "tessera/world.h"
#include "trace/intersect.h"
#include "trace/terminator.h"
#include "world/triangle4.h"
#include "world/world_data.h"

namespace tessera::testing {

// Failures out of trials.
struct Count {
    std::uint64_t failures = 0;
    std::uint64_t trials = 0;

    void add(bool failed) {
        ++trials;
        failures += failed ? 1 : 0;
    }
    Count& operator+=(const Count& o) {
        failures += o.failures;
        trials += o.trials;
        return *this;
    }
    double rate() const { return trials == 0 ? 0 : static_cast<double>(failures) / trials; }
};

// Pixels of `a` with a channel more than `tolerance` codes of 255 from the same pixel of `b`,
// both through the transfer curve (what a PNG would show).
inline Count differing_pixels(const Image& a, const Image& b, Transfer transfer,
                              int tolerance = 2) {
    const std::vector<std::uint8_t> x = to_8bit(a, transfer), y = to_8bit(b, transfer);
    Count c;
    for (std::size_t i = 0; i < x.size(); i += 3) {
        bool off = false;
        for (int k = 0; k < 3; ++k)
            off = off || std::abs(int{x[i + k]} - int{y[i + k]}) > tolerance;
        c.add(off);
    }
    return c;
}

// Pixels with a NaN or infinite channel.
inline Count nonfinite_pixels(const Image& image) {
    Count c;
    const float* p = image.data();
    for (std::size_t i = 0; i < image.pixel_count(); ++i)
        c.add(!std::isfinite(p[3 * i]) || !std::isfinite(p[3 * i + 1]) ||
              !std::isfinite(p[3 * i + 2]));
    return c;
}

inline Image render_image(const Scene& scene, int threads = 1) {
    const World world(scene);
    RenderOptions o;
    o.threads = threads;
    return render(world, o).image;
}

// ---------------------------------------------------------------------------------------------
// 1. A unit sphere far away and small.

// Quadruple precision (113-bit significand, in software): the exact answer for the sphere
// test, to some 1e-33.
__extension__ typedef __float128 Quad;

inline Quad quad_sqrt(Quad a) {
    if (a <= 0) return 0;
    Quad x = std::sqrt(static_cast<double>(a));  // 53 bits; two Newton steps reach 113
    x = (x + a / x) / 2;
    x = (x + a / x) / 2;
    return (x + a / x) / 2;
}

struct QuadVec {
    Quad x, y, z;
};
inline QuadVec quad(const Vec3& v) {
    return {v.x, v.y, v.z};
}

struct ExactSphereHit {
    bool hit = false;
    double t = 0;       // the nearer root ahead of the origin
    double margin = 0;  // (r^2 |d|^2 - |f x d|^2) / (r^2 |d|^2): > 0 hit, < 0 miss
};

// The ray o + t d against the sphere, with the discriminant in Lagrange's form
// r^2 |d|^2 - |f x d|^2 (f = o - centre): the products of doubles are exact in 113 bits, so
// the sign is right for every ray that is not within 1e-30 of tangency.
inline ExactSphereHit exact_sphere(const Vec3& center, double radius, const Vec3& o,
                                   const Vec3& d) {
    const QuadVec f{Quad(o.x) - center.x, Quad(o.y) - center.y, Quad(o.z) - center.z};
    const QuadVec q = quad(d);
    const Quad cx = f.y * q.z - f.z * q.y, cy = f.z * q.x - f.x * q.z, cz = f.x * q.y - f.y * q.x;
    const Quad a = q.x * q.x + q.y * q.y + q.z * q.z;
    const Quad r2a = Quad(radius) * radius * a;
    const Quad disc = r2a - (cx * cx + cy * cy + cz * cz);
    ExactSphereHit e;
    e.margin = static_cast<double>(disc / r2a);
    if (disc < 0) return e;
    const Quad b = f.x * q.x + f.y * q.y + f.z * q.z;
    const Quad root = quad_sqrt(disc);
    // The roots (-b -+ root) / a, each computed without cancellation.
    const Quad far = b < 0 ? (-b + root) / a : (-b - root) / a;
    const Quad c = f.x * f.x + f.y * f.y + f.z * f.z - Quad(radius) * radius;
    const Quad near = c / (a * far);
    const Quad t0 = std::min(near, far), t1 = std::max(near, far);
    if (!(t1 > 0)) return e;
    e.hit = true;
    e.t = static_cast<double>(t0 > 0 ? t0 : t1);
    return e;
}

struct FarSphere {
    double distance = 0;
    Count naive_pixels, tessera_pixels;    // camera rays whose hit or miss is wrong
    Count naive_grazing, tessera_grazing;  // rays passing (1 -+ grazing_margin) r from the centre
    double naive_t_error = 0, tessera_t_error = 0;          // worst relative error of t
    double naive_depth_error = 0, tessera_depth_error = 0;  // worst |t - t_exact| / r
};

inline constexpr double kGrazingMargin = 1e-5;

// A unit sphere `distance` away in a general direction, framed to fill 80% of a side x side
// image from a camera at the origin; every pixel's ray, and 4 * side rays that pass the
// sphere at (1 -+ kGrazingMargin) radii, against the exact answer.
inline FarSphere far_sphere(double distance, int side) {
    FarSphere out;
    out.distance = distance;
    const Vec3 toward = normalize(Vec3{0.36, 0.48, 0.8});
    const Vec3 center = toward * distance;
    Scene s;
    s.image = {side, side};
    s.camera.position = {0, 0, 0};
    s.camera.look_at = center;
    s.camera.fov = 2 * std::atan(1.25 / distance) * 180 / std::numbers::pi;
    s.objects.push_back(Sphere{center, 1});
    const World world(s);
    const detail::WorldData& w = world.data();

    auto judge = [&](const detail::Ray& r, Count& naive, Count& ours) {
        const ExactSphereHit e = exact_sphere(center, 1, r.origin, r.dir);
        double t0, t1;
        const bool naive_roots = naive::sphere_roots(center, 1, r.origin, r.dir, t0, t1);
        const bool naive_hit = naive_roots && t1 > 0;
        detail::Hit hit;
        const bool ours_hit = detail::closest_hit(w, r, hit);
        naive.add(naive_hit != e.hit);
        // A NaN t would slip through the error maxima below (max(x, NaN) is x): count it.
        ours.add(ours_hit != e.hit || (ours_hit && !std::isfinite(hit.t)));
        if (!e.hit) return;
        if (naive_hit) {
            const double t = t0 > 0 ? t0 : t1;
            out.naive_t_error = std::max(out.naive_t_error, std::fabs(t - e.t) / e.t);
            out.naive_depth_error = std::max(out.naive_depth_error, std::fabs(t - e.t));
        }
        if (ours_hit) {
            out.tessera_t_error = std::max(out.tessera_t_error, std::fabs(hit.t - e.t) / e.t);
            out.tessera_depth_error = std::max(out.tessera_depth_error, std::fabs(hit.t - e.t));
        }
    };
    for (int y = 0; y < side; ++y) {
        for (int x = 0; x < side; ++x)
            judge(w.camera.ray(x + 0.5, y + 0.5), out.naive_pixels, out.tessera_pixels);
    }
    // Grazing rays: around the silhouette, just inside and just outside.
    const Vec3 e1 = normalize(cross(toward, {0, 1, 0})), e2 = cross(e1, toward);
    const int n = 4 * side;
    for (int i = 0; i < n; ++i) {
        const double angle = 2 * std::numbers::pi * (i / 2) / (n / 2);
        const double p = i % 2 == 0 ? 1 - kGrazingMargin : 1 + kGrazingMargin;
        const Vec3 side_dir = e1 * std::cos(angle) + e2 * std::sin(angle);
        const double sin_a = p / distance;
        const Vec3 d = normalize(toward * std::sqrt(1 - sin_a * sin_a) + side_dir * sin_a);
        judge({{0, 0, 0}, d}, out.naive_grazing, out.tessera_grazing);
    }
    return out;
}

// The same for a triangle mesh: an icosphere of radius 1 (20 * 4^levels flat triangles)
// `distance` away, framed the same way. The reference is Moller-Trumbore in double against
// every triangle, from the ray's own origin moved along the ray to 3 units before the
// mesh's centre (exact on the line to 1e-16 of the distance), so that no coordinate it
// subtracts is larger than the mesh; the naive side is the same test from the ray's origin,
// as the textbook writes it.
struct FarMesh {
    double distance = 0;
    std::uint64_t triangles = 0;
    Count naive_pixels, tessera_pixels;  // camera rays whose hit or miss is wrong
};

inline FarMesh far_mesh(double distance, int levels, int side) {
    FarMesh out;
    out.distance = distance;
    const Vec3 toward = normalize(Vec3{0.36, 0.48, 0.8});
    const Vec3 center = toward * distance;
    Scene s;
    s.image = {side, side};
    s.camera.position = {0, 0, 0};
    s.camera.look_at = center;
    s.camera.fov = 2 * std::atan(1.25 / distance) * 180 / std::numbers::pi;
    Mesh mesh = icosphere(levels);
    mesh.normals.clear();
    mesh.transform.translate = center;
    s.objects.push_back(mesh);
    const World world(s);
    const detail::WorldData& w = world.data();
    out.triangles = w.info.triangles;
    const detail::Affine affine(mesh.transform);
    std::vector<naive::V3<double>> p;
    for (const Vec3& v : mesh.positions)
        p.push_back(naive::to_v3<double>(affine.point(v)));
    auto mesh_hit = [&](const Vec3& o, const Vec3& d) {
        const naive::V3<double> od = naive::to_v3<double>(o), dd = naive::to_v3<double>(d);
        for (const Index3& t : mesh.triangles) {
            double th;
            if (naive::moller_trumbore(p[t[0]], p[t[1]], p[t[2]], od, dd, th)) return true;
        }
        return false;
    };
    for (int y = 0; y < side; ++y) {
        for (int x = 0; x < side; ++x) {
            const detail::Ray r = w.camera.ray(x + 0.5, y + 0.5);
            const bool exact =
                mesh_hit(r.origin + (dot(center - r.origin, r.dir) - 3) * r.dir, r.dir);
            detail::Hit hit;
            const bool ours = detail::closest_hit(w, r, hit);
            out.tessera_pixels.add(ours != exact || (ours && !std::isfinite(hit.t)));
            out.naive_pixels.add(mesh_hit(r.origin, r.dir) != exact);
        }
    }
    return out;
}

// ---------------------------------------------------------------------------------------------
// 2. Rays leaving a surface, at every scale.

inline constexpr double kWhittedSize = 10;  // the Whitted scene spans about 10 units

// The scene scaled by `scale`, then moved by about `translation` times its (scaled) size.
inline Scene scaled_whitted(const Scene& base, double scale, double translation) {
    const double cell = scale;  // the floor's checker has cubes of side 1
    return transform_scene(base, scale,
                           checker_safe_translation(translation * kWhittedSize * scale, cell));
}

struct ScaleCase {
    double scale = 1, translation = 0;
    Count tessera;             // pixels off by more than 2/255 from the unit-scale image
    Count tessera_nonfinite;   // NaN or infinite pixels
    std::vector<Count> naive;  // the same, per fixed epsilon
    std::vector<Count> naive_nonfinite;
};

// The references of the sweep: the unit-scale image as render() makes it.
struct ScaleReference {
    Scene base;
    Image image;
};
inline ScaleReference scale_reference(const Scene& base, int threads) {
    return {base, render_image(base, threads)};
}

inline ScaleCase scale_case(const ScaleReference& ref, double scale, double translation,
                            const std::vector<double>& epsilons, int threads) {
    ScaleCase c;
    c.scale = scale;
    c.translation = translation;
    const Scene scene = scaled_whitted(ref.base, scale, translation);
    const World world(scene);
    RenderOptions o;
    o.threads = threads;
    const Image ours = render(world, o).image;
    const Transfer transfer = scene.render.transfer;
    c.tessera = differing_pixels(ours, ref.image, transfer);
    c.tessera_nonfinite = nonfinite_pixels(ours);
    for (double epsilon : epsilons) {
        // Shadow rays lifted off the dome's smooth triangles as the renderer does: only the
        // offset policy differs from the reference.
        const Image naive = OffsetTracer(world.data(), fixed_epsilon(epsilon), true).render();
        c.naive.push_back(differing_pixels(naive, ref.image, transfer));
        c.naive_nonfinite.push_back(nonfinite_pixels(naive));
    }
    return c;
}

// ---------------------------------------------------------------------------------------------
// 3. Rays through the shared edges and vertices of a closed mesh.

struct LeakCase {
    std::uint64_t triangles = 0;
    double translation = 0;
    Count naive_double;   // Moller-Trumbore in double, world coordinates
    Count naive_float;    // Moller-Trumbore in float, relative to the anchor (Tessera's storage)
    Count tessera;        // closest_hit through the world
    Count tessera_image;  // background pixels of a render from inside
};

// A closed icosphere of radius 1 (20 * 4^levels triangles) moved by (t, t, t), the camera
// inside it off its centre, and `rays` rays aimed at points of its edges (half) and at its
// vertices (half). The mesh is convex, so each ray leaves it exactly once, through the point
// aimed at: the naive test is asked of the triangles around that edge or vertex (every
// triangle that touches it, or its ends), Tessera's of the whole world. A leak is a ray that
// no triangle stops. Then a render from inside against a white background: every pixel not
// black is a leak.
// With `every_triangle`, the naive test is asked of every triangle of the mesh instead (slow:
// to check that the triangles around the point are all that matter).
inline LeakCase leak_case(int levels, double translation, std::uint64_t rays, int image_side,
                          std::uint64_t seed, bool every_triangle = false) {
    LeakCase out;
    out.translation = translation;
    Mesh mesh = icosphere(levels);
    mesh.normals.clear();
    mesh.transform.translate = {translation, translation, translation};
    Material black;
    black.color = {0, 0, 0};
    black.diffuse = 0;
    mesh.material = black;
    Scene s;
    s.render.background = {1, 1, 1};
    s.render.max_depth = 0;
    const Vec3 center{translation, translation, translation};
    const Vec3 eye = center + Vec3{0.11, -0.07, 0.05};
    s.camera.position = eye;
    s.camera.look_at = eye + Vec3{0.3, 0.2, 1};
    s.camera.fov = 100;
    s.image = {std::max(image_side, 1), std::max(image_side, 1)};
    s.objects.push_back(mesh);
    const World world(s);
    const detail::WorldData& w = world.data();
    out.triangles = w.info.triangles;

    // The vertices as the world has them (the same transform), in double and as the blocks'
    // floats relative to the anchor.
    const detail::Affine affine(mesh.transform);
    std::vector<Vec3> p(mesh.positions.size());
    for (std::size_t i = 0; i < p.size(); ++i)
        p[i] = affine.point(mesh.positions[i]);
    const Vec3 anchor = w.anchors.at(0);
    std::vector<naive::V3<float>> pf(p.size());
    for (std::size_t i = 0; i < p.size(); ++i)
        pf[i] = {static_cast<float>(p[i].x - anchor.x), static_cast<float>(p[i].y - anchor.y),
                 static_cast<float>(p[i].z - anchor.z)};
    std::vector<std::vector<std::uint32_t>> around(p.size());
    std::set<std::pair<std::uint32_t, std::uint32_t>> edge_set;
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
        const Index3& tri = mesh.triangles[t];
        for (int k = 0; k < 3; ++k) {
            around[tri[k]].push_back(t);
            edge_set.insert(std::minmax(tri[k], tri[(k + 1) % 3]));
        }
    }
    const std::vector<std::pair<std::uint32_t, std::uint32_t>> edges(edge_set.begin(),
                                                                     edge_set.end());

    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0, 1);
    const naive::V3<double> o_d = naive::to_v3<double>(eye);
    const naive::V3<float> o_f{static_cast<float>(eye.x - anchor.x),
                               static_cast<float>(eye.y - anchor.y),
                               static_cast<float>(eye.z - anchor.z)};
    std::vector<std::uint32_t> candidates;
    for (std::uint64_t i = 0; i < rays; ++i) {
        Vec3 target;
        candidates.clear();
        if (i % 2 == 0) {
            const auto& [a, b] = edges[rng() % edges.size()];
            target = p[a] + unit(rng) * (p[b] - p[a]);
            candidates = around[a];
            candidates.insert(candidates.end(), around[b].begin(), around[b].end());
        } else {
            const auto v = static_cast<std::uint32_t>(rng() % p.size());
            target = p[v];
            candidates = around[v];
        }
        if (every_triangle) {
            candidates.resize(mesh.triangles.size());
            for (std::uint32_t t = 0; t < candidates.size(); ++t)
                candidates[t] = t;
        }
        const detail::Ray ray{eye, normalize(target - eye)};
        detail::Hit hit;
        out.tessera.add(!detail::closest_hit(w, ray, hit) || !std::isfinite(hit.t));
        const naive::V3<double> d_d = naive::to_v3<double>(ray.dir);
        const naive::V3<float> d_f = naive::to_v3<float>(ray.dir);
        bool hit_d = false, hit_f = false;
        for (std::uint32_t t : candidates) {
            const Index3& tri = mesh.triangles[t];
            double td;
            float tf;
            hit_d = hit_d || naive::moller_trumbore(naive::to_v3<double>(p[tri[0]]),
                                                    naive::to_v3<double>(p[tri[1]]),
                                                    naive::to_v3<double>(p[tri[2]]), o_d, d_d, td);
            hit_f =
                hit_f || naive::moller_trumbore(pf[tri[0]], pf[tri[1]], pf[tri[2]], o_f, d_f, tf);
        }
        out.naive_double.add(!hit_d);
        out.naive_float.add(!hit_f);
    }
    if (image_side > 0) {
        RenderOptions o;
        o.threads = 1;
        const Image image = render(world, o).image;
        for (std::size_t i = 0; i < image.pixel_count(); ++i) {
            const float* px = image.data() + 3 * i;
            out.tessera_image.add(px[0] != 0 || px[1] != 0 || px[2] != 0);
        }
    }
    return out;
}

// ---------------------------------------------------------------------------------------------
// 4. The tutorial's r + s + t == 1.0.

struct BarycentricCase {
    double scale = 1;
    Count tutorial_missed, tessera_missed;  // true hits rejected
    Count tutorial_false, tessera_false;    // true misses accepted
};

// Random triangles of size about `scale`, centred about 10 * scale from the origin, and rays
// from random directions through a random point of each: inside, with every barycentric at
// least 1e-3 (a true hit), or outside, one barycentric at most -1e-3 (a true miss). The
// tutorial's test in double; Tessera's block test, the triangle stored as the world stores it
// (float, relative to its box centre).
inline BarycentricCase barycentric_case(double scale, int triangles, std::uint64_t seed) {
    BarycentricCase out;
    out.scale = scale;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1), unit(0, 1);
    auto random_unit = [&] {
        for (;;) {
            const Vec3 v{u(rng), u(rng), u(rng)};
            const double l = length(v);
            if (l > 0.1 && l <= 1) return v / l;
        }
    };
    for (int i = 0; i < triangles; ++i) {
        const Vec3 c = random_unit() * (10 * scale);
        const Vec3 a = c + random_unit() * scale, b = c + random_unit() * scale,
                   cc = c + random_unit() * scale;
        if (length(cross(b - a, cc - a)) < 0.05 * scale * scale) continue;  // not a sliver
        detail::Aabb box;
        for (const Vec3& v : {a, b, cc})
            box.extend(v);
        const Vec3 anchor = box.centroid();
        detail::Triangle4 block{};
        const Vec3* v[3] = {&a, &b, &cc};
        for (int k = 0; k < 3; ++k) {
            for (int axis = 0; axis < 3; ++axis)
                block.v[k][axis][0] = static_cast<float>((*v[k])[axis] - anchor[axis]);
        }
        for (int inside = 0; inside < 2; ++inside) {
            double w0, w1, w2;
            for (;;) {
                w1 = unit(rng);
                w2 = unit(rng);
                if (inside) {
                    if (w1 + w2 > 1) w1 = 1 - w1, w2 = 1 - w2;
                    w0 = 1 - w1 - w2;
                    if (std::min({w0, w1, w2}) >= 1e-3) break;
                } else {
                    w1 = 3 * w1 - 1;
                    w2 = 3 * w2 - 1;
                    w0 = 1 - w1 - w2;
                    if (std::min({w0, w1, w2}) <= -1e-3) break;
                }
            }
            const Vec3 target = w0 * a + w1 * b + w2 * cc;
            const Vec3 origin = target + random_unit() * (3 * scale);
            const Vec3 d = normalize(target - origin);
            double t;
            const bool tutorial = naive::tutorial_triangle(a, b, cc, origin, d, t);
            float o[3], ts[4], b1[4], b2[4];
            detail::local_origin(origin, anchor, 1.0, o);
            const bool ours =
                (detail::intersect4(block, o, detail::ShearRay(d), INFINITY, ts, b1, b2) & 1) != 0;
            if (inside) {
                out.tutorial_missed.add(!tutorial);
                out.tessera_missed.add(!ours || !std::isfinite(ts[0]) || !std::isfinite(b1[0]) ||
                                       !std::isfinite(b2[0]));
            } else {
                out.tutorial_false.add(tutorial);
                out.tessera_false.add(ours);
            }
        }
    }
    return out;
}

// ---------------------------------------------------------------------------------------------
// 5. Degenerate input: scenes that put every primitive in its worst case.

struct TortureScene {
    std::string name;
    Scene scene;
};

// Each scene is `side` x `side`, with a point light, mirrors and glass where they matter, so
// that shadow, reflected and refracted rays meet the worst case too.
inline std::vector<TortureScene> torture_scenes(int side) {
    std::vector<TortureScene> out;
    Material mirror;
    mirror.color = {0.6, 0.6, 0.6};
    mirror.specular = 0.5;
    mirror.reflectivity = 0.5;
    Material glass;
    glass.diffuse = 0.1;
    glass.specular = 0.5;
    glass.reflectivity = 0.1;
    glass.transparency = 0.9;
    glass.ior = 1.5;
    auto base = [&](const Vec3& eye, const Vec3& at, double fov) {
        Scene s;
        s.image = {side, side};
        s.camera.position = eye;
        s.camera.look_at = at;
        s.camera.fov = fov;
        s.ambient = {0.1, 0.1, 0.1};
        s.render.background = {0.2, 0.3, 0.5};
        s.lights.push_back(PointLight{eye + Vec3{1, 3, -1}});
        return s;
    };
    {  // The limb of a sphere: a field of view of 1e-6 degrees around its silhouette.
        Scene s = base({1, 0, -10}, {1, 0, 0}, 1e-6);
        s.objects.push_back(Sphere{{0, 0, 0}, 1, glass});
        out.push_back({"grazing rays at a sphere's silhouette", s});
    }
    {  // An odd side: the middle row of rays runs exactly in the floor's plane and the
       // polygon's.
        Scene s = base({0, 0, -5}, {0, 0, 0}, 60);
        s.image = {side | 1, side | 1};
        s.objects.push_back(Plane{{0, 0, 0}, {0, 1, 0}, mirror});
        s.objects.push_back(Polygon{{{-1, 0, 1}, {1, 0, 1}, {1, 0, 3}, {-1, 0, 3}}, mirror});
        Mesh m;
        m.positions = {{-2, 0, 0}, {-1, 0, 0}, {-1.5, 0, 1}};
        m.triangles = {{0, 1, 2}};
        s.objects.push_back(m);
        out.push_back({"rays in the plane of a plane, a polygon, a triangle", s});
    }
    {  // The camera exactly on surfaces: a sphere's, looking in and out.
        Scene s = base({0, 0, -1}, {0, 0, 0}, 120);
        s.objects.push_back(Sphere{{0, 0, 0}, 1, glass});
        out.push_back({"camera on a sphere, looking in", s});
        s.camera.look_at = {0, 0, -2};
        out.push_back({"camera on a sphere, looking out", s});
    }
    {  // On a plane, a polygon and a triangle: the eye at a vertex and on an edge.
        Scene s = base({0, 0, 0}, {0.3, 1, 0.2}, 120);
        s.objects.push_back(Plane{{0, 0, 0}, {0, 1, 0}, mirror});
        s.objects.push_back(Polygon{{{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}, mirror});
        s.objects.push_back(Triangle{{Vec3{0, 0, 0}, Vec3{0, 0, 1}, Vec3{0, 1, 0}}});
        out.push_back({"camera on a plane, at polygon and triangle vertices", s});
        s.camera.position = {0.5, 0, 0};
        out.push_back({"camera on polygon and triangle edges", s});
    }
    {  // Inside glass (below the plane y = 0, its back), looking up through every angle of
       // incidence around the critical one (41.8 degrees for ior 1.5).
        Scene s = base({0, -1, 0}, {0, 0, 0}, 170);
        s.camera.up = {0, 0, 1};
        s.objects.push_back(Plane{{0, 0, 0}, {0, 1, 0}, glass});
        s.objects.push_back(Plane{{0, 2, 0}, {0, -1, 0}, mirror});
        out.push_back({"total internal reflection around the critical angle", s});
        Scene ball = base({0, 0, 0.6}, {0, 1, 0.6}, 170);
        ball.camera.up = {0, 0, 1};
        ball.objects.push_back(Sphere{{0, 0, 0}, 1, glass});
        out.push_back({"total internal reflection inside a glass sphere", ball});
    }
    {  // Degenerate mesh triangles (dropped), needles down to below float's range, slivers,
       // and a polygon with collinear vertices on the test line.
        Scene s = base({0.5, 0.4, -2}, {0.5, 0.3, 0}, 40);
        Mesh m;
        m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 0, 0}};
        m.triangles = {{0, 1, 2}, {0, 3, 1}, {1, 1, 1}};  // collinear, repeated, one vertex
        for (double h : {1e-3, 1e-9, 1e-20, 1e-30, 1e-39, 1e-45, 1e-300}) {
            const auto i = static_cast<std::uint32_t>(m.positions.size());
            const double y = 0.1 + 0.1 * static_cast<double>(i);
            m.positions.push_back({0, y, 0});
            m.positions.push_back({1, y, 0});
            m.positions.push_back({0.5, y + h, 0});
            m.triangles.push_back({i, i + 1, i + 2});
        }
        m.material = mirror;
        s.objects.push_back(m);
        s.objects.push_back(Polygon{
            {{-1, -1, 1}, {0, -1, 1}, {1, -1, 1}, {1, 0.3, 1}, {1, 1, 1}, {-1, 1, 1}}, glass});
        s.objects.push_back(
            Triangle{{Vec3{0, -0.5, 0.5}, Vec3{1e-30, -0.5, 0.5}, Vec3{0.5, 2, 0.5}}});
        out.push_back({"degenerate, needle-thin and sliver triangles; collinear polygon", s});
    }
    for (double r : {1e-300, 1e-30, 1e30, 1e150, 1e300}) {  // zero is refused by validation
        Scene s = base({0, 0, -5}, {0, 0, 0}, 60);
        s.objects.push_back(Sphere{{0, 0, r}, r, mirror});  // its surface through the origin
        s.objects.push_back(Sphere{{0, 0, 0}, r, glass});   // the camera inside (or far out)
        char name[48];
        std::snprintf(name, sizeof name, "sphere of radius %g", r);
        out.push_back({name, s});
    }
    return out;
}

// Calls f(x) for every number of the scene model in `s` (every coordinate, size, colour
// channel, coefficient and angle), so that a test can poison each one in turn.
template <class F>
void for_each_number(Scene& s, F&& f) {
    auto vec = [&](Vec3& v) {
        f(v.x);
        f(v.y);
        f(v.z);
    };
    auto material = [&](Material& m) {
        vec(m.color);
        for (double* x :
             {&m.diffuse, &m.specular, &m.shininess, &m.reflectivity, &m.transparency, &m.ior})
            f(*x);
        if (m.pattern) {
            vec(m.pattern->color);
            f(m.pattern->size);
        }
    };
    auto ref = [&](MaterialRef& r) {
        if (auto* m = std::get_if<Material>(&r)) material(*m);
    };
    vec(s.camera.position);
    vec(s.camera.look_at);
    vec(s.camera.up);
    f(s.camera.fov);
    vec(s.render.background);
    f(s.render.min_weight);
    if (s.render.adaptive) f(s.render.adaptive->threshold);
    vec(s.ambient);
    for (auto& [name, m] : s.materials)
        material(m);
    for (Light& light : s.lights) {
        if (auto* p = std::get_if<PointLight>(&light)) {
            vec(p->position);
            vec(p->color);
            f(p->intensity);
        } else {
            auto& r = std::get<RectLight>(light);
            for (Vec3* v : {&r.corner, &r.edge_u, &r.edge_v, &r.color})
                vec(*v);
            f(r.intensity);
        }
    }
    for (Object& o : s.objects) {
        if (auto* sphere = std::get_if<Sphere>(&o)) {
            vec(sphere->center);
            f(sphere->radius);
            ref(sphere->material);
        } else if (auto* plane = std::get_if<Plane>(&o)) {
            vec(plane->point);
            vec(plane->normal);
            ref(plane->material);
        } else if (auto* polygon = std::get_if<Polygon>(&o)) {
            for (Vec3& v : polygon->vertices)
                vec(v);
            ref(polygon->material);
        } else if (auto* triangle = std::get_if<Triangle>(&o)) {
            for (Vec3& v : triangle->vertices)
                vec(v);
            if (triangle->normals) {
                for (Vec3& n : *triangle->normals)
                    vec(n);
            }
            ref(triangle->material);
        } else {
            auto& mesh = std::get<Mesh>(o);
            for (Vec3& v : mesh.positions)
                vec(v);
            for (Vec3& n : mesh.normals)
                vec(n);
            vec(mesh.transform.scale);
            vec(mesh.transform.rotate);
            vec(mesh.transform.translate);
            ref(mesh.material);
        }
    }
}

// The Whitted scene with one of everything else added: an area light, adaptive sampling, a
// smooth triangle, an inline material with a pattern.
inline Scene everything_scene(Scene whitted) {
    whitted.render.adaptive = AdaptiveSpec{};
    whitted.lights.push_back(RectLight{{-1, 5, -1}, {2, 0, 0}, {0, 0, 2}});
    Material m;
    m.pattern = CheckerPattern{{0, 0, 1}, 0.5};
    whitted.objects.push_back(
        Triangle{{Vec3{0, 0, 5}, Vec3{1, 0, 5}, Vec3{0, 1, 5}},
                 std::array<Vec3, 3>{Vec3{0, 0, -1}, Vec3{0, 0.1, -1}, Vec3{0.1, 0, -1}},
                 m});
    return whitted;
}

// Every number of `scene` in turn set to NaN, +inf and -inf: the failures are the scenes that
// validation lets through (and World builds), which must be none.
inline Count poisoned_numbers_accepted(const Scene& scene) {
    Scene probe = scene;
    std::size_t numbers = 0;
    for_each_number(probe, [&](double&) { ++numbers; });
    Count c;
    for (std::size_t k = 0; k < numbers; ++k) {
        for (double bad :
             {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
              -std::numeric_limits<double>::infinity()}) {
            Scene s = scene;
            std::size_t i = 0;
            for_each_number(s, [&](double& x) {
                if (i++ == k) x = bad;
            });
            const bool validated = !validate(s).has_value();
            bool built = true;
            try {
                const World world(s);
            } catch (const SceneException&) {
                built = false;  // refused before any work
            }
            c.add(validated || built);
        }
    }
    return c;
}

// Spheres and triangles of size 10^k, seen from 3 sizes away: `rays` rays at known hits
// (through the middle of the triangle, or 0.5 radii from the sphere's centre) and known misses
// (0.3 sizes outside). Wrong: a hit missed, a miss hit, or a non-finite t.
struct SizeCase {
    double size = 1;
    Count naive_sphere, tessera_sphere;      // textbook quadratic / closest_hit
    Count naive_triangle, tessera_triangle;  // Moller-Trumbore in double / closest_hit
};

inline SizeCase size_case(double size, int rays) {
    SizeCase out;
    out.size = size;
    const Vec3 a{0, 0, 0}, b{size, 0, 0}, c{0, size, 0};
    Scene tri;
    Mesh m;
    m.positions = {a, b, c};
    m.triangles = {{0, 1, 2}};
    tri.objects.push_back(m);
    Scene ball;
    ball.objects.push_back(Sphere{{0, 0, 0}, size});
    const World tri_world(tri), ball_world(ball);
    for (int i = 0; i < rays; ++i) {
        // The rays' directions are worked out at unit size and their points then scaled:
        // directions do not change with the size, and squaring a length of 1e200 (or 1e-200)
        // in the harness itself would overflow (underflow) and measure nothing.
        const double a0 = 0.3 + 0.6 * i / rays;
        const Vec3 from = normalize(Vec3{std::cos(a0), std::sin(a0) * 0.5, -1}) * 3;
        for (int hit = 0; hit < 2; ++hit) {
            // The triangle: its centroid, or a point beyond its long edge.
            const Vec3 target = hit ? Vec3{1.0 / 3, 1.0 / 3, 0} : Vec3{0.8, 0.5, 0};
            const Vec3 o = (target + from) * size;
            const Vec3 d = normalize(-from);
            double t;
            const bool naive =
                naive::moller_trumbore(naive::to_v3<double>(a), naive::to_v3<double>(b),
                                       naive::to_v3<double>(c), naive::to_v3<double>(o),
                                       naive::to_v3<double>(d), t) &&
                std::isfinite(t);
            detail::Hit h;
            const bool ours =
                detail::closest_hit(tri_world.data(), {o, d}, h) && std::isfinite(h.t);
            out.naive_triangle.add(naive != static_cast<bool>(hit));
            out.tessera_triangle.add(ours != static_cast<bool>(hit));
            // The sphere: a line 0.5 or 1.3 radii from its centre.
            const Vec3 side = normalize(cross(from, {0, 1, 0})) * (hit ? 0.5 : 1.3);
            const Vec3 so = (side + from) * size;
            const Vec3 sd = normalize(-from);
            double t0, t1;
            const bool naive_s = naive::sphere_roots({0, 0, 0}, size, so, sd, t0, t1) &&
                                 std::isfinite(t0) && std::isfinite(t1) && t1 > 0;
            const bool ours_s =
                detail::closest_hit(ball_world.data(), {so, sd}, h) && std::isfinite(h.t);
            out.naive_sphere.add(naive_s != static_cast<bool>(hit));
            out.tessera_sphere.add(ours_s != static_cast<bool>(hit));
        }
    }
    return out;
}

// ---------------------------------------------------------------------------------------------
// 6. The shadow terminator of a low-poly sphere with smooth normals.

struct TerminatorCase {
    std::uint64_t triangles = 0;
    // Lit pixels (N_shading . L > 0) whose shadow ray the sphere itself blocks, shadow rays
    // leaving the flat triangle (the textbook) and the smooth surface (terminator.h).
    Count flat, smooth;
};

// An icosphere of radius 1 (20 * 4^levels triangles) with the sphere's normals at its
// vertices, seen from a camera, lit by a point light from each of eight directions around
// it, square to the view so that the terminator faces the camera. Nothing else is in the
// scene and the smooth surface is convex: no point the shading normal calls lit is in shadow,
// so every such pixel whose shadow ray is blocked (by the mesh itself) is the artefact.
inline TerminatorCase terminator_case(int levels, int side) {
    TerminatorCase out;
    Scene s;
    s.image = {side, side};
    s.camera.position = {0.3, 0.2, -4};
    s.camera.look_at = {0, 0, 0};
    s.camera.fov = 32;
    s.objects.push_back(icosphere(levels));
    const World world(s);
    const detail::WorldData& w = world.data();
    out.triangles = w.info.triangles;
    std::vector<std::pair<detail::Ray, detail::Surface>> seen;
    for (int y = 0; y < side; ++y) {
        for (int x = 0; x < side; ++x) {
            const detail::Ray r = w.camera.ray(x + 0.5, y + 0.5);
            detail::Hit hit;
            if (detail::closest_hit(w, r, hit)) seen.emplace_back(r, detail::surface_at(w, r, hit));
        }
    }
    for (int k = 0; k < 8; ++k) {
        const double a = 2 * std::numbers::pi * (k + 0.3) / 8;
        const Vec3 light = Vec3{std::cos(a), std::sin(a), 0.1} * 20;
        for (const auto& [ray, surface] : seen) {
            const Vec3 l = normalize(light - surface.point);
            if (!(dot(surface.shading_normal, l) > 0)) continue;
            const Vec3 flat = detail::offset_origin(surface, l);
            out.flat.add(detail::occluded(w, {flat, l}, length(light - flat)));
            const Vec3 smooth =
                detail::offset_origin(detail::shadow_surface(w, surface, -ray.dir), l);
            out.smooth.add(detail::occluded(w, {smooth, l}, length(light - smooth)));
        }
    }
    return out;
}

// The artefact as render() draws it: the icosphere alone, white and diffuse, no ambient
// light, one point light; a pixel whose shading normal faces the light (N_shading . L above
// 1e-3) but which the renderer draws black was shadowed by the mesh itself. Counts what the
// renderer's Tracer does (render()), or with `flat_shadow_origins` the same shading model
// with its shadow rays leaving the flat triangles, as the textbook does (OffsetTracer).
inline Count rendered_terminator_artefacts(int levels, int side, bool flat_shadow_origins = false) {
    Scene s;
    s.image = {side, side};
    s.camera.position = {0.3, 0.2, -4};
    s.camera.look_at = {0, 0, 0};
    s.camera.fov = 32;
    const Vec3 light = Vec3{1, 0.25, 0.1} * 20;
    s.lights.push_back(PointLight{light});
    s.objects.push_back(icosphere(levels));
    const World world(s);
    RenderOptions o;
    o.threads = 1;
    const detail::WorldData& w = world.data();
    const Image image = flat_shadow_origins ? OffsetTracer(w, tessera_offsets(), false).render()
                                            : render(world, o).image;
    Count c;
    for (int y = 0; y < side; ++y) {
        for (int x = 0; x < side; ++x) {
            const detail::Ray r = w.camera.ray(x + 0.5, y + 0.5);
            detail::Hit hit;
            if (!detail::closest_hit(w, r, hit)) continue;
            const detail::Surface surface = detail::surface_at(w, r, hit);
            if (!(dot(surface.shading_normal, normalize(light - surface.point)) > 1e-3)) continue;
            c.add(image.at(x, y).x == 0);
        }
    }
    return c;
}

}  // namespace tessera::testing
