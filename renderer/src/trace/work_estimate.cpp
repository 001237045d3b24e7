#include "tessera/work_estimate.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <variant>
#include <vector>

namespace tessera {
namespace {

// What the scene's materials allow a hit to spawn (shading.cpp, Tracer::bounce): a
// refracted ray of weight factor t and a reflected one of factor r, or, under total internal
// reflection (only where ior != 1: at 1, Snell's law always refracts), one reflected ray of
// factor r + t. Each factor is the largest of any material an object uses: a heavier child
// never has fewer descendants, so the tree of the largest factors bounds every real one.
struct Factors {
    double refraction = 0;  // the largest t
    double reflection = 0;  // the largest r
    double total = 0;       // the largest r + t, as the tracer adds them, of a material with TIR
    bool lit = false;       // some material takes light: its hits trace shadow rays
};

void take(const Material& m, Factors& f) {
    f.refraction = std::max(f.refraction, m.transparency);
    f.reflection = std::max(f.reflection, m.reflectivity);
    if (m.transparency > 0 && m.ior != 1)
        f.total = std::max(f.total, m.reflectivity + m.transparency);
    f.lit = f.lit || m.diffuse > 0 || m.specular > 0;
}

const MaterialRef& material_of(const Object& o) {
    return std::visit([](const auto& object) -> const MaterialRef& { return object.material; }, o);
}

Factors factors_of(const Scene& scene) {
    Factors f;
    for (const Object& o : scene.objects) {
        const MaterialRef& ref = material_of(o);
        if (const auto* name = std::get_if<std::string>(&ref)) {
            const auto it = scene.materials.find(*name);
            take(it != scene.materials.end() ? it->second : Material{}, f);
        } else if (const auto* inline_material = std::get_if<Material>(&ref)) {
            take(*inline_material, f);
        } else {
            take(Material{}, f);
        }
    }
    return f;
}

// The shadow rays of one shading point: a point light's one, an area light's samples, and an
// adaptive one's probes too where it has fewer probes than samples (the probes may disagree).
double shadow_rays(const Scene& scene) {
    double rays = 0;
    for (const Light& light : scene.lights) {
        if (const auto* rect = std::get_if<RectLight>(&light)) {
            rays += rect->samples;
            if (rect->adaptive) {
                const double side = std::ldexp(1.0, *rect->adaptive) + 1;
                if (side * side < rect->samples) rays += side * side;
            }
        } else {
            rays += 1;
        }
    }
    return rays;
}

// The largest ray tree from a camera ray, each node costing `node` rays. A node is reached by
// a path of `a` refractions, `b` reflections and `c` total internal reflections (depth
// a + b + c, weight t^a r^b s^c); it spawns a child while its depth is under max_depth and the
// child's weight is at least min_weight, and takes whichever of its two choices (refraction
// and reflection, or TIR alone) gives more rays. Nodes are counted once per (a, b, c), which
// makes it O(max_depth^3) at worst instead of 2^max_depth; past kMaxStates the weight cut-off
// is left out, which only adds rays.
class TreeBound {
  public:
    TreeBound(const Scene& scene, const Factors& f, double node)
        : max_depth_(scene.render.max_depth), min_weight_(scene.render.min_weight), node_(node) {
        const double factor[3] = {f.refraction, f.reflection, f.total};
        for (int k = 0; k < 3; ++k) {
            has_[k] = factor[k] > 0;
            log_[k] = has_[k] ? std::log(factor[k]) : 0;
        }
    }

    double rays() {
        if (min_weight_ > 0) {
            try {
                return rays_from(0, 0, 0);
            } catch (const TooManyStates&) {
                memo_.clear();
            }
        }
        return uncut();
    }

  private:
    static constexpr std::size_t kMaxStates = 1u << 18;
    struct TooManyStates {};

    // The tree without the weight cut-off: every node below max_depth spawns its children.
    double uncut() const {
        const int both = has_[0] + has_[1], alone = has_[2];
        double below = 0;  // the rays under a node one level deeper
        for (int depth = max_depth_; depth >= 0; --depth)
            below = node_ + (depth < max_depth_ ? std::max(both, alone) * below : 0);
        return below;
    }

    // Whether the tracer may spawn a child whose path has these counts. The tracer multiplies
    // the weights in path order, rounding at each step, while this adds logarithms: a relative
    // slack of 1e-9 covers both roundings over the 1000 steps max_depth allows.
    bool spawns(int a, int b, int c) const {
        const double terms[3] = {a * log_[0], b * log_[1], c * log_[2]};
        const double log_min = std::log(min_weight_);
        double sum = 0, scale = 1 + std::fabs(log_min);
        for (double t : terms) {
            sum += t;
            scale += std::fabs(t);
        }
        return sum + 1e-9 * scale >= log_min;
    }

    double rays_from(int a, int b, int c) {
        const std::uint64_t key = static_cast<std::uint64_t>(a) |
                                  static_cast<std::uint64_t>(b) << 20 |
                                  static_cast<std::uint64_t>(c) << 40;
        if (const auto it = memo_.find(key); it != memo_.end()) return it->second;
        if (memo_.size() >= kMaxStates) throw TooManyStates{};
        double rays = node_;
        if (a + b + c < max_depth_) {
            double split = 0, total = 0;
            if (has_[0] && spawns(a + 1, b, c)) split += rays_from(a + 1, b, c);
            if (has_[1] && spawns(a, b + 1, c)) split += rays_from(a, b + 1, c);
            if (has_[2] && spawns(a, b, c + 1)) total = rays_from(a, b, c + 1);
            rays += std::max(split, total);
        }
        memo_.emplace(key, rays);
        return rays;
    }

    int max_depth_;
    double min_weight_;
    double node_;
    bool has_[3];
    double log_[3];
    std::unordered_map<std::uint64_t, double> memo_;
};

}  // namespace

double worst_case_rays_per_sample(const Scene& scene) {
    if (scene.objects.empty()) return 1;  // the camera ray, which meets nothing
    Factors f = factors_of(scene);
    // Under the SPD procedure a transparent hit reflects whatever its reflectivity (a larger
    // factor only adds rays, so the bound still holds).
    if (scene.render.spd_rays) f.reflection = std::max(f.reflection, f.refraction);
    return TreeBound(scene, f, 1 + (f.lit ? shadow_rays(scene) : 0)).rays();
}

double worst_case_rays(const Scene& scene, std::uint64_t pixels) {
    const RenderSettings& s = scene.render;
    const double samples = s.adaptive ? s.adaptive->max_samples + 8.0 * s.samples : s.samples;
    return static_cast<double>(pixels) * samples * worst_case_rays_per_sample(scene);
}

}  // namespace tessera
