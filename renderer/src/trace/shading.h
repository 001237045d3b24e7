// The classic recursive model (docs/scene-format.md, "Shading"): ambient, Lambert and Phong
// terms per light sample with shadow factors, then mirror reflection and refraction to
// max_depth, each child ray only when its weight is at least min_weight.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "core/ray.h"
#include "tessera/render_stats.h"
#include "trace/hash.h"
#include "trace/intersect.h"
#include "trace/sampler.h"
#include "trace/surface.h"
#include "world/bundle_cull.h"
#include "world/world_data.h"

namespace tessera::detail {

// What names a ray's random choices (its area lights' sample points): `path`, from the seed,
// the pixel and the ray's branch (each child ray derives its own), and the camera sample's
// place in its batch of camera samples. An area light of L samples takes, for camera sample
// `index` of a batch of `count`, the points index * L ... index * L + L - 1 of one pattern of
// count * L points for the batch and path, so that over a pixel's camera samples the shadow
// rays are stratified together, not only within each camera sample (sobol: one progressive
// sequence for the pixel, whatever the count).
struct SampleKey {
    std::uint64_t path = 0;
    std::uint64_t batch = 0;
    std::uint32_t index = 0;
    std::uint32_t count = 1;

    SampleKey child(std::uint64_t label) const { return {hash(path, label), batch, index, count}; }
};

// Whether the shadow rays of a block's points toward each light (one from each point) are
// worth tracing as one packet (traverse_packet_any): on a world large enough for packets, of
// triangle meshes mostly, whose lights are all point lights. (Small worlds keep light
// buffers, which serve their point lights better.) Measured, whole renders at 1920x1080 on
// one thread against shading each pixel alone: terrains of 10k, 100k and 1M triangles 4%, 6%
// and 9% faster, the teapot 2%; but the sphereflake of 7,381 spheres 5% slower.
bool block_shadow_packets_pay(const WorldData& w);

class Tracer {
  public:
    // Counts every ray it traces into `stats`. One Tracer per thread: it keeps scratch space
    // and per-light shadow hints, which change the speed but never the result. `cancel`, when
    // set, is read every kCancelInterval rays: once it is seen, the Tracer traces nothing more
    // (every ray then returns at once, its colour meaningless) and stop_after() is true.
    Tracer(const WorldData& world, RenderStats& stats, const std::atomic<bool>* cancel = nullptr);

    // Rays between two reads of the cancel flag: well under a millisecond of tracing, so that a
    // render stops soon after the flag is set even inside one pixel's ray tree. Fewer where
    // each ray is dearer: every ray tests every plane (they are not in the BVH). A shading
    // point counts as many rays as its lights have samples, and shadow rays traced as packets
    // read the flag every kCheckEvery + 1 rays too (a light of many samples).
    static constexpr int kCancelInterval = 1024;
    static constexpr int kCheckEvery = 63;

    // Colour seen along a camera ray, its random choices named by `key`.
    Color trace_camera(const Ray& ray, const SampleKey& key);
    // The same for a camera sample alone in its batch, named by one key (tests).
    Color trace_camera(const Ray& ray, std::uint64_t key) {
        return trace_camera(ray, SampleKey{key});
    }

    // The same, for a camera ray whose closest hit is already known (from a packet):
    // `hit` is null for a ray that hit nothing.
    Color shade_camera(const Ray& ray, const Hit* hit, const SampleKey& key);
    // shade_camera() for the `count` (at most kPacketSize) camera rays of a block, with the
    // same colours in out[i], and in traced[i] the number of rays each traced. Where
    // block_shadow_packets_pay(), the block's shadow rays toward each light are one packet.
    void shade_camera(const Ray* rays, const Hit* const* hits, const SampleKey* keys, int count,
                      Color* out, std::uint64_t* traced);

    // Rays traced so far, of every kind.
    std::uint64_t rays() const { return stats_.rays(); }

    // Counts `rays` toward the next read of the cancel flag; true once the flag was seen.
    bool stop_after(int rays) { return (countdown_ -= rays) <= 0 && stop_now(); }

  private:
    // What shading a hit needs of its material and of the ray's side of the surface.
    struct Frame {
        const Material* material;
        Color color;     // the surface colour, pattern applied
        bool from_back;  // the ray meets the back of the surface
        Vec3 facing;     // the geometric normal, turned toward the ray
        Vec3 normal;     // the shading normal, turned likewise
        Vec3 view;       // toward the ray's origin
        bool lit;        // the material takes light (diffuse or specular)
    };
    [[gnu::always_inline]] Frame frame(const Ray& ray, const Surface& s) const;

    // Colour seen along a ray that leaves surface `from` (reflected or refracted).
    Color trace(const Ray& ray, const Surface& from, int depth, double weight,
                const SampleKey& key);
    Color shade(const Ray& ray, const Surface& surface, int depth, double weight,
                const SampleKey& key);
    // `color` (ambient and direct light) plus the reflected and refracted rays' colours.
    [[gnu::always_inline]] Color bounce(const Ray& ray, const Surface& s, const Frame& f, int depth,
                                        double weight, const SampleKey& key, Color color);
    // Sum over light samples of S * E * (diffuse * C * N.L + specular * (R.V)^shininess).
    Color direct(const Surface& surface, const Vec3& normal, const Vec3& view,
                 const Material& material, const Color& color, const SampleKey& key);
    // Into culled_, the items that the `count` shadow rays toward light `li` from within
    // `slack` of `point` may meet; false where there is no such list to make (bundle_cull.h,
    // light_buffer.h), and the rays walk the BVH.
    bool candidate_items(std::size_t li, const Vec3& point, double slack, int count);
    // Transmittances of `count` shadow rays toward one light, as packets where they can share
    // the traversal.
    void shadow_factors(const Ray* rays, const double* tmax, int count, BlockerHint& hint,
                        Color* out);
    // An adaptive area light's probes from `s` (surface normal `n`; the rays start from
    // `from`, as the samples' do): true with the one transmittance they all agree on in
    // `agreed`, false when they differ or when part of the light is behind the surface (then
    // every sample needs its own ray).
    bool probes_agree(const Surface& s, const RayOrigins& from, const Vec3& n,
                      const LightSource& light, BlockerHint& hint, Color& agreed);

    // Reads the cancel flag (the countdown has run out); true once it was seen.
    bool stop_now();

    const WorldData& world_;
    RenderStats& stats_;
    std::vector<BlockerHint> hints_;  // per light
    bool block_shadow_packets_;       // shade_camera() for a block traces shadow packets
    // Scratch space for one light's samples: their pattern, and their shadow rays.
    std::vector<Point2> light_points_;
    std::vector<Ray> shadow_rays_;
    std::vector<double> shadow_tmax_;
    std::vector<double> shadow_n_dot_l_;
    std::vector<Color> shadow_;
    ItemList culled_;  // the items a light's shadow rays from one point may meet
    // Scratch space for an adaptive area light's probe rays.
    std::vector<Ray> probe_rays_;
    std::vector<double> probe_tmax_;
    std::vector<Color> probe_shadow_;
    // Cancellation.
    const std::atomic<bool>* cancel_;
    int interval_;                     // kCancelInterval, less for many planes
    int point_cost_ = 0;               // a shading point's light samples, at most the interval
    int countdown_ = kCancelInterval;  // rays left before the next read of the flag
    bool stopped_ = false;             // the flag was seen: the countdown stays run out
};

}  // namespace tessera::detail
