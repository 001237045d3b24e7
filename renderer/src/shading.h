// The classic recursive model (docs/scene-format.md, "Shading"): ambient, Lambert and Phong
// terms per light sample with shadow factors, then mirror reflection and refraction to
// max_depth, each child ray only when its weight is at least min_weight.
#pragma once

#include <cstdint>
#include <vector>

#include "intersect.h"
#include "ray.h"
#include "sampler.h"
#include "surface.h"
#include "tessera/render.h"
#include "world_data.h"

namespace tessera::detail {

class Tracer {
  public:
    // Counts every ray it traces into `stats`. One Tracer per thread: it keeps scratch space
    // and per-light shadow hints, which change the speed but never the result.
    Tracer(const WorldData& world, RenderStats& stats);

    // Colour seen along a camera ray. `key` names the ray's random choices; it comes from the
    // seed, the pixel and the sample index, and each child ray derives its own from it.
    Color trace_camera(const Ray& ray, std::uint64_t key);

    // The same, for a camera ray whose closest hit is already known (from a packet):
    // `hit` is null for a ray that hit nothing.
    Color shade_camera(const Ray& ray, const Hit* hit, std::uint64_t key);

  private:
    Color trace(const Ray& ray, int depth, double weight, std::uint64_t key);
    Color shade(const Ray& ray, const Surface& surface, int depth, double weight,
                std::uint64_t key);
    // Sum over light samples of S * E * (diffuse * C * N.L + specular * (R.V)^shininess).
    Color direct(const Surface& surface, const Vec3& normal, const Vec3& view,
                 const Material& material, const Color& color, std::uint64_t key);
    // Transmittances of `count` shadow rays toward one light, as packets where they can share
    // the traversal.
    void shadow_factors(const Ray* rays, const double* tmax, int count, BlockerHint& hint,
                        Color* out);
    // An adaptive area light's probes from `s` (surface normal `n`; the rays start from
    // `from`, as the samples' do): true with the one transmittance they all agree on in
    // `agreed`, false when they differ or when part of the light is behind the surface (then
    // every sample needs its own ray).
    bool probes_agree(const Surface& s, const Surface& from, const Vec3& n,
                      const LightSource& light, BlockerHint& hint, Color& agreed);

    const WorldData& world_;
    RenderStats& stats_;
    std::vector<BlockerHint> hints_;  // per light
    // Scratch space for one light's samples: their pattern, and their shadow rays.
    std::vector<Point2> light_points_;
    std::vector<Ray> shadow_rays_;
    std::vector<double> shadow_tmax_;
    std::vector<double> shadow_n_dot_l_;
    std::vector<Color> shadow_;
    // Scratch space for an adaptive area light's probe rays.
    std::vector<Ray> probe_rays_;
    std::vector<double> probe_tmax_;
    std::vector<Color> probe_shadow_;
};

}  // namespace tessera::detail
