// embree_bench: Tessera's BVH against Intel Embree 3 on the very same rays.
//
//   embree_bench [--triangles N] [--size WxH] [--threads 1,2] [--repeat R] [--csv FILE]
//
// The scene is the terrain of ../shared/peers/povray/gen_mesh.py (the POV-Ray mesh bench) with
// about N triangles, seen from that bench's camera. The rays: one primary ray per pixel
// centre, and for every primary hit one shadow ray toward the bench's point light. Both
// libraries trace the same arrays of rays; their answers are compared (hit or miss, distance,
// occlusion) before any time is reported, so that a faster wrong answer cannot win.
//
// Timed: Tessera as its renderer traces these rays, camera rays as one packet per 4x4 pixel
// block (closest_hits) and each block's shadow rays as one packet (transmittance, with the
// blocker hint a render worker keeps, where block_shadow_packets_pay); Embree's rtcIntersect1 and
// rtcOccluded1 (single rays, the target's peer), and rtcIntersect16 / rtcOccluded16 on packets
// of 16. Build time is each library's own (Tessera: World from the Scene; Embree: rtcCommitScene
// with RTC_BUILD_QUALITY_HIGH, and the default quality for reference), each the best of
// --repeat builds taken in turn; and for each --threads count, Tessera's World built on that
// many threads against Embree's default quality (RTC_BUILD_QUALITY_MEDIUM, what users get) on
// a device of that many threads. Memory: Tessera's BVH
// nodes, references and triangles as stored for tracing; Embree's bytes from its memory
// monitor callback; the whole World (WorldInfo::bytes) beside them. The peak RSS is this
// process's: both libraries' structures and the rays. This program is the only one that links
// Embree.
#include <embree3/rtcore.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "terrain.h"
#include "tessera/world.h"
#include "trace/intersect.h"
#include "trace/shading.h"

namespace {

using tessera::Vec3;
using Clock = std::chrono::steady_clock;

struct Options {
    long triangles = 1000000;
    int width = 1920, height = 1080;
    std::vector<int> threads{1, 2};
    int repeat = 3;
    std::string csv;
};

[[noreturn]] void usage(const char* why) {
    std::fprintf(stderr,
                 "embree_bench: %s\nusage: embree_bench [--triangles N] [--size WxH] "
                 "[--threads 1,2] [--repeat R] [--csv FILE]\n",
                 why);
    std::exit(2);
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) usage(("missing value after " + a).c_str());
            return argv[++i];
        };
        if (a == "--triangles") {
            o.triangles = std::atol(value().c_str());
            if (o.triangles < 2) usage("--triangles wants at least 2");
        } else if (a == "--size") {
            if (std::sscanf(value().c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 1 ||
                o.height < 1)
                usage("--size wants WxH");
        } else if (a == "--threads") {
            o.threads.clear();
            std::stringstream list(value());
            for (std::string t; std::getline(list, t, ',');)
                o.threads.push_back(std::atoi(t.c_str()));
            if (o.threads.empty() || *std::min_element(o.threads.begin(), o.threads.end()) < 1)
                usage("--threads wants positive counts");
        } else if (a == "--repeat") {
            o.repeat = std::max(1, std::atoi(value().c_str()));
        } else if (a == "--csv") {
            o.csv = value();
        } else {
            usage(("unknown argument " + a).c_str());
        }
    }
    return o;
}

// The bench's point light, mesh.pov's (a light of the scene, so that the world is one the
// renderer would shade with it).
const Vec3 kLight{-12, 5, -2};

struct RaySet {
    std::vector<tessera::detail::Ray> primary;
    std::vector<tessera::detail::Ray> shadow;
    std::vector<double> shadow_tmax;
    // Block k's shadow rays are shadow[shadow_block[k] .. shadow_block[k + 1]).
    std::vector<std::size_t> shadow_block;
};

// Primary rays of the bench's camera (POV-Ray's mesh.pov: 60 degrees horizontal), in 4x4
// pixel blocks so that a packet of 16 is one block; shadow rays from Tessera's primary hits.
RaySet make_rays(const tessera::World& world, const Options& o) {
    RaySet rays;
    const Vec3 eye{0, 4, -9}, target{0, 0.6, 3}, light = kLight;
    const Vec3 forward = tessera::normalize(target - eye);
    const Vec3 right = tessera::normalize(tessera::cross(forward, Vec3{0, 1, 0}));
    const Vec3 up = tessera::cross(right, forward);
    const double half_w = std::tan(30 * std::numbers::pi / 180);
    const double half_h = half_w * o.height / o.width;
    std::vector<std::size_t> primary_block;
    for (int by = 0; by < o.height; by += 4) {
        for (int bx = 0; bx < o.width; bx += 4) {
            primary_block.push_back(rays.primary.size());
            for (int y = by; y < std::min(by + 4, o.height); ++y) {
                for (int x = bx; x < std::min(bx + 4, o.width); ++x) {
                    const double u = (2 * (x + 0.5) / o.width - 1) * half_w;
                    const double v = (1 - 2 * (y + 0.5) / o.height) * half_h;
                    rays.primary.push_back({eye, tessera::normalize(forward + u * right + v * up)});
                }
            }
        }
    }
    primary_block.push_back(rays.primary.size());
    for (std::size_t k = 0; k + 1 < primary_block.size(); ++k) {
        rays.shadow_block.push_back(rays.shadow.size());
        for (std::size_t i = primary_block[k]; i < primary_block[k + 1]; ++i) {
            const auto& r = rays.primary[i];
            tessera::detail::Hit hit;
            if (!tessera::detail::closest_hit(world.data(), r, hit)) continue;
            const auto s = tessera::detail::surface_at(world.data(), r, hit);
            const Vec3 dir = tessera::normalize(light - s.point);
            const Vec3 origin = tessera::detail::offset_origin(s, dir);
            rays.shadow.push_back({origin, dir});
            rays.shadow_tmax.push_back(tessera::length(light - origin));
        }
    }
    rays.shadow_block.push_back(rays.shadow.size());
    return rays;
}

// Runs body(begin, end) over [0, count) in chunks of 4096 on `threads` threads; seconds.
template <class Body>
double timed(std::size_t count, int threads, Body&& body) {
    std::atomic<std::size_t> next{0};
    const auto start = Clock::now();
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
        pool.emplace_back([&] {
            for (;;) {
                const std::size_t begin = next.fetch_add(4096);
                if (begin >= count) return;
                body(begin, std::min(count, begin + 4096));
            }
        });
    }
    for (auto& th : pool)
        th.join();
    return std::chrono::duration<double>(Clock::now() - start).count();
}

template <class F>
double best_of(int repeat, F&& f) {
    double best = std::numeric_limits<double>::infinity();
    for (int r = 0; r < repeat; ++r)
        best = std::min(best, f());
    return best;
}

std::atomic<long long> g_embree_bytes{0};
bool memory_monitor(void*, ssize_t bytes, bool) {
    g_embree_bytes += bytes;
    return true;
}

struct EmbreeScene {
    RTCDevice device;
    RTCScene scene;
    double build_s = 0;
};

// threads > 0: Embree's device (its build) on that many threads; 0: all the hardware's.
EmbreeScene embree_scene(const tessera::Mesh& mesh, RTCBuildQuality quality, int threads = 0) {
    EmbreeScene e;
    const std::string config = threads > 0 ? "threads=" + std::to_string(threads) : "";
    e.device = rtcNewDevice(config.c_str());
    rtcSetDeviceMemoryMonitorFunction(e.device, memory_monitor, nullptr);
    e.scene = rtcNewScene(e.device);
    rtcSetSceneBuildQuality(e.scene, quality);
    RTCGeometry geom = rtcNewGeometry(e.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geom, quality);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          mesh.positions.size()));
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        v[3 * i] = static_cast<float>(mesh.positions[i].x);
        v[3 * i + 1] = static_cast<float>(mesh.positions[i].y);
        v[3 * i + 2] = static_cast<float>(mesh.positions[i].z);
    }
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), mesh.triangles.size()));
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        for (int k = 0; k < 3; ++k)
            idx[3 * i + k] = mesh.triangles[i][k];
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(e.scene, geom);
    rtcReleaseGeometry(geom);
    const auto start = Clock::now();
    rtcCommitScene(e.scene);
    e.build_s = std::chrono::duration<double>(Clock::now() - start).count();
    return e;
}

// Embree traces in single precision: a shadow ray starting on a surface needs its usual
// tnear epsilon (the terrain spans 20 units; 1e-4 is about 12 float ulps there), where
// Tessera's double origins are already offset past their error bound.
constexpr float kEmbreeShadowTnear = 1e-4f;

void to_embree(const tessera::detail::Ray& r, double tmax, RTCRay& e, float tnear = 0) {
    e.org_x = static_cast<float>(r.origin.x);
    e.org_y = static_cast<float>(r.origin.y);
    e.org_z = static_cast<float>(r.origin.z);
    e.dir_x = static_cast<float>(r.dir.x);
    e.dir_y = static_cast<float>(r.dir.y);
    e.dir_z = static_cast<float>(r.dir.z);
    e.tnear = tnear;
    e.tfar = tmax > 3e38 ? std::numeric_limits<float>::infinity() : static_cast<float>(tmax);
    e.time = 0;
    e.mask = 0xffffffffu;
    e.id = 0;
    e.flags = 0;
}

double peak_rss_mb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse(argc, argv);
    const int n = tessera::bench::terrain_side(o.triangles);
    tessera::Scene scene;
    scene.objects.push_back(tessera::bench::terrain(n));
    scene.lights.push_back(tessera::PointLight{kLight});
    const long tris = 2L * (n - 1) * (n - 1);

    // The builds, each side's best of `repeat`, taken in turn (as the trace times are): the
    // first touch of fresh memory on a virtual machine costs several times a later one, and
    // whichever side built first would pay for the other's.
    const auto& mesh = std::get<tessera::Mesh>(scene.objects[0]);
    std::optional<tessera::World> built;
    std::optional<EmbreeScene> embree_built;
    double tessera_build_s = std::numeric_limits<double>::infinity(),
           embree_build_s = tessera_build_s;
    double embree_bytes = 0;
    for (int r = 0; r < o.repeat; ++r) {
        built.reset();
        const auto t0 = Clock::now();
        built.emplace(scene);
        tessera_build_s =
            std::min(tessera_build_s, std::chrono::duration<double>(Clock::now() - t0).count());
        if (embree_built) {
            rtcReleaseScene(embree_built->scene);
            rtcReleaseDevice(embree_built->device);
        }
        g_embree_bytes = 0;
        embree_built = embree_scene(mesh, RTC_BUILD_QUALITY_HIGH);
        embree_bytes = static_cast<double>(g_embree_bytes.load());
        embree_build_s = std::min(embree_build_s, embree_built->build_s);
    }
    const tessera::World& world = *built;
    EmbreeScene& embree = *embree_built;
    // Nodes, leaf items and triangle blocks: what the traversal reads (as Embree's count).
    const double tessera_bytes = static_cast<double>(world.info().bvh_bytes);
    // The whole World as held (WorldInfo::bytes): the BVH and triangles above, and the rest
    // (shading normals, UVs, materials, per-triangle data, boxes kept for culling).
    const double world_bytes = static_cast<double>(world.info().bytes);
    double embree_default_build_s;
    {
        EmbreeScene medium = embree_scene(mesh, RTC_BUILD_QUALITY_MEDIUM);
        embree_default_build_s = medium.build_s;
        rtcReleaseScene(medium.scene);
        rtcReleaseDevice(medium.device);
    }

    const RaySet rays = make_rays(world, o);
    const std::size_t np = rays.primary.size(), ns = rays.shadow.size();
    const tessera::detail::WorldData& wd = world.data();
    // Block k's shadow rays as the renderer traces them (Tracer::shade_camera and
    // shadow_factors): transmittance, with the blocker hint of the thread, of the block's
    // rays toward the light as one packet where block_shadow_packets_pay(), a lone ray and
    // otherwise each ray alone. The factors go to out[0 .. count - 1].
    const bool shadow_packets = tessera::detail::block_shadow_packets_pay(wd);
    const auto shadow_block = [&](std::size_t k, tessera::detail::BlockerHint& hint,
                                  tessera::Color* out) {
        const std::size_t first = rays.shadow_block[k], end = rays.shadow_block[k + 1];
        if (shadow_packets && end - first > 1) {
            tessera::detail::transmittance(wd, &rays.shadow[first], &rays.shadow_tmax[first],
                                           static_cast<int>(end - first), hint, out);
        } else {
            for (std::size_t i = first; i < end; ++i)
                out[i - first] =
                    tessera::detail::transmittance(wd, rays.shadow[i], rays.shadow_tmax[i], hint);
        }
    };

    // Answers first: hit or miss and distance for primary rays, occlusion for shadow rays.
    std::vector<float> tessera_t(np, -1), embree_t(np, -1);
    std::vector<char> tessera_occ(ns), embree_occ(ns);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (std::size_t i = 0; i < np; ++i) {
        tessera::detail::Hit hit;
        if (tessera::detail::closest_hit(world.data(), rays.primary[i], hit))
            tessera_t[i] = static_cast<float>(hit.t);
        RTCRayHit rh;
        to_embree(rays.primary[i], std::numeric_limits<double>::infinity(), rh.ray);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(embree.scene, &ctx, &rh);
        if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) embree_t[i] = rh.ray.tfar;
    }
    {
        // Tessera's answers from the very code that is timed below (tessera_shadow).
        tessera::detail::BlockerHint hint;
        tessera::Color out[tessera::detail::kPacketSize];
        for (std::size_t k = 0; k + 1 < rays.shadow_block.size(); ++k) {
            const std::size_t first = rays.shadow_block[k];
            shadow_block(k, hint, out);
            for (std::size_t i = first; i < rays.shadow_block[k + 1]; ++i)
                tessera_occ[i] = max_component(out[i - first]) <= 0;
        }
    }
    for (std::size_t i = 0; i < ns; ++i) {
        RTCRay r;
        to_embree(rays.shadow[i], rays.shadow_tmax[i], r, kEmbreeShadowTnear);
        rtcOccluded1(embree.scene, &ctx, &r);
        embree_occ[i] = r.tfar < 0;
    }
    std::size_t hit_mismatch = 0, t_mismatch = 0, occ_mismatch = 0, hits = 0;
    for (std::size_t i = 0; i < np; ++i) {
        hits += tessera_t[i] >= 0;
        if ((tessera_t[i] >= 0) != (embree_t[i] >= 0)) {
            ++hit_mismatch;
        } else if (tessera_t[i] >= 0 &&
                   std::fabs(tessera_t[i] - embree_t[i]) > 1e-4f * tessera_t[i]) {
            ++t_mismatch;
        }
    }
    std::size_t only_tessera = 0;
    for (std::size_t i = 0; i < ns; ++i) {
        occ_mismatch += tessera_occ[i] != embree_occ[i];
        only_tessera += tessera_occ[i] && !embree_occ[i];
    }
    std::printf("terrain %ld triangles, %dx%d: %zu primary rays (%zu hits), %zu shadow rays\n",
                tris, o.width, o.height, np, hits, ns);
    std::printf(
        "agreement: hit/miss differs on %zu primary rays (%.4f%%), distance on %zu, "
        "occlusion on %zu shadow rays (%.4f%%; %zu occluded for Tessera only)\n",
        hit_mismatch, 100.0 * hit_mismatch / np, t_mismatch, occ_mismatch,
        100.0 * occ_mismatch / std::max<std::size_t>(1, ns), only_tessera);
    std::printf(
        "build: tessera %.3f s, embree high %.3f s (ratio %.2f), embree default %.3f s; "
        "memory: tessera %.1f B/tri (the whole World %.1f), embree high %.1f B/tri; peak RSS "
        "%.0f MB (this process: both libraries' structures and the rays)\n",
        tessera_build_s, embree_build_s, tessera_build_s / embree_build_s, embree_default_build_s,
        tessera_bytes / tris, world_bytes / tris, embree_bytes / tris, peak_rss_mb());

    std::FILE* csv = o.csv.empty() ? nullptr : std::fopen(o.csv.c_str(), "w");
    if (csv) {
        std::fprintf(csv,
                     "triangles,threads,rays,tessera_s,embree1_s,embree16_s,ratio1,ratio16,"
                     "tessera_build_s,embree_build_s,build_ratio,tessera_bytes_per_tri,"
                     "embree_bytes_per_tri,peak_rss_mb,hit_mismatch,occlusion_mismatch,"
                     "tessera_primary_s,tessera_shadow_s,embree1_primary_s,embree1_shadow_s,"
                     "embree16_primary_s,embree16_shadow_s,embree_default_build_s,"
                     "tessera_build_threads_s,embree_default_build_threads_s,"
                     "tessera_world_bytes_per_tri\n");
    }
    // The six workloads, each a function of a range of rays.
    // Primary rays as the renderer traces them: 4x4 pixel blocks as packets.
    auto tessera_primary = [&](std::size_t b, std::size_t e) {
        tessera::detail::Hit packet_hits[16];
        bool found[16];
        for (std::size_t i = b; i < e; i += 16) {
            tessera::detail::closest_hits(wd, &rays.primary[i],
                                          static_cast<int>(std::min<std::size_t>(16, e - i)),
                                          packet_hits, found);
        }
    };
    // Shadow rays as the renderer traces them (blocks b .. e - 1, the answers in
    // shadow_block above).
    auto tessera_shadow = [&](std::size_t b, std::size_t e) {
        tessera::Color out[tessera::detail::kPacketSize];
        tessera::detail::BlockerHint hint;  // per thread, as each render worker keeps one
        for (std::size_t k = b; k < e; ++k)
            shadow_block(k, hint, out);
    };
    auto embree1_primary = [&](std::size_t b, std::size_t e) {
        RTCIntersectContext c;
        rtcInitIntersectContext(&c);
        for (std::size_t i = b; i < e; ++i) {
            RTCRayHit rh;
            to_embree(rays.primary[i], std::numeric_limits<double>::infinity(), rh.ray);
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(embree.scene, &c, &rh);
        }
    };
    auto embree1_shadow = [&](std::size_t b, std::size_t e) {
        RTCIntersectContext c;
        rtcInitIntersectContext(&c);
        for (std::size_t i = b; i < e; ++i) {
            RTCRay r;
            to_embree(rays.shadow[i], rays.shadow_tmax[i], r, kEmbreeShadowTnear);
            rtcOccluded1(embree.scene, &c, &r);
        }
    };
    auto pack = [&](const std::vector<tessera::detail::Ray>& src, const double* tmax, std::size_t b,
                    std::size_t e, RTCRayHit16& p, int* valid) {
        for (std::size_t k = 0; k < 16; ++k) {
            const std::size_t i = b + k < e ? b + k : b;
            valid[k] = b + k < e ? -1 : 0;
            RTCRay r;
            to_embree(src[i], tmax ? tmax[i] : 1e39, r, tmax ? kEmbreeShadowTnear : 0.0f);
            p.ray.org_x[k] = r.org_x;
            p.ray.org_y[k] = r.org_y;
            p.ray.org_z[k] = r.org_z;
            p.ray.dir_x[k] = r.dir_x;
            p.ray.dir_y[k] = r.dir_y;
            p.ray.dir_z[k] = r.dir_z;
            p.ray.tnear[k] = r.tnear;
            p.ray.tfar[k] = r.tfar;
            p.ray.time[k] = 0;
            p.ray.mask[k] = 0xffffffffu;
            p.ray.id[k] = 0;
            p.ray.flags[k] = 0;
            p.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        }
    };
    auto embree16_primary = [&](std::size_t b, std::size_t e) {
        RTCIntersectContext c;
        rtcInitIntersectContext(&c);
        alignas(64) RTCRayHit16 p;
        alignas(64) int valid[16];
        for (std::size_t i = b; i < e; i += 16) {
            pack(rays.primary, nullptr, i, std::min(e, i + 16), p, valid);
            rtcIntersect16(valid, embree.scene, &c, &p);
        }
    };
    auto embree16_shadow = [&](std::size_t b, std::size_t e) {
        RTCIntersectContext c;
        rtcInitIntersectContext(&c);
        alignas(64) RTCRayHit16 p;
        alignas(64) int valid[16];
        for (std::size_t i = b; i < e; i += 16) {
            pack(rays.shadow, rays.shadow_tmax.data(), i, std::min(e, i + 16), p, valid);
            rtcOccluded16(valid, embree.scene, &c, &p.ray);
        }
    };

    std::printf("%7s | %-21s | %-21s | %-21s | %7s %7s\n", "", "tessera s", "embree 1-ray s",
                "embree 16-ray s", "ratio", "ratio");
    std::printf("%7s | %10s %10s | %10s %10s | %10s %10s | %7s %7s\n", "threads", "primary",
                "shadow", "primary", "shadow", "primary", "shadow", "vs 1", "vs 16");
    for (int threads : o.threads) {
        // The builds on this many threads (Tessera's World, Embree's default quality), each the
        // best of `repeat` taken in turn: the build ratio of every thread count.
        double build_t = std::numeric_limits<double>::infinity(), embree_default_t = build_t;
        for (int r = 0; r < o.repeat; ++r) {
            const auto t0 = Clock::now();
            { const tessera::World w(scene, threads); }
            build_t = std::min(build_t, std::chrono::duration<double>(Clock::now() - t0).count());
            EmbreeScene medium = embree_scene(mesh, RTC_BUILD_QUALITY_MEDIUM, threads);
            embree_default_t = std::min(embree_default_t, medium.build_s);
            rtcReleaseScene(medium.scene);
            rtcReleaseDevice(medium.device);
        }
        std::printf("build on %d threads: tessera %.4f s, embree default %.4f s (ratio %.2f)\n",
                    threads, build_t, embree_default_t, build_t / embree_default_t);
        auto measure = [&](auto& body, std::size_t count) {
            return best_of(o.repeat, [&] { return timed(count, threads, body); });
        };
        const double tp = measure(tessera_primary, np);
        const double ts = measure(tessera_shadow, rays.shadow_block.size() - 1);
        const double e1p = measure(embree1_primary, np), e1s = measure(embree1_shadow, ns);
        const double e16p = measure(embree16_primary, np), e16s = measure(embree16_shadow, ns);
        const double tessera_s = tp + ts, embree1_s = e1p + e1s, embree16_s = e16p + e16s;
        std::printf("%7d | %10.4f %10.4f | %10.4f %10.4f | %10.4f %10.4f | %7.2f %7.2f\n", threads,
                    tp, ts, e1p, e1s, e16p, e16s, tessera_s / embree1_s, tessera_s / embree16_s);
        const double total_rays = static_cast<double>(np + ns);
        if (csv) {
            std::fprintf(
                csv,
                "%ld,%d,%.0f,%.5f,%.5f,%.5f,%.3f,%.3f,%.4f,%.4f,%.3f,%.1f,%.1f,%.0f,%zu,%zu,"
                "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.1f\n",
                tris, threads, total_rays, tessera_s, embree1_s, embree16_s, tessera_s / embree1_s,
                tessera_s / embree16_s, tessera_build_s, embree_build_s,
                tessera_build_s / embree_build_s, tessera_bytes / tris, embree_bytes / tris,
                peak_rss_mb(), hit_mismatch, occ_mismatch, tp, ts, e1p, e1s, e16p, e16s,
                embree_default_build_s, build_t, embree_default_t, world_bytes / tris);
        }
    }
    if (csv) std::fclose(csv);
    rtcReleaseScene(embree.scene);
    rtcReleaseDevice(embree.device);
    return 0;
}
