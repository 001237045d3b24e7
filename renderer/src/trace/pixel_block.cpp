#include "trace/pixel_block.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "trace/hash.h"
#include "trace/intersect.h"
#include "trace/sampler.h"

namespace tessera::detail {
namespace {

// Label of the camera sample patterns among a pixel's keys.
constexpr std::uint64_t kCameraPattern = 0xca3e7aull;

// One pixel's running estimate: the sum of its samples and, for adaptive sampling, the sums
// of its samples in consecutive groups of equal size (a power of two), at most kGroups of
// them: when a group completes with kGroups full, neighbouring pairs merge. The spread of the
// group means measures the error at the rate the samples actually converge (low-discrepancy
// groups converge faster than independent samples, and the spread of their means shows it).
struct PixelEstimate {
    static constexpr int kGroups = 16;
    std::uint64_t key = 0;  // from the seed and the pixel: the root of all its random choices
    int x = 0, y = 0;
    Color sum;
    int n = 0;
    Color groups[kGroups];
    int full = 0;        // complete groups
    int group_size = 1;  // samples per group
    Color partial;       // the sum of the samples of the group being filled
    int partial_n = 0;
    std::uint64_t rays = 0;  // traced for its samples (at least the camera rays)

    // Starts the estimate of pixel (px, py) over whatever this one held. The groups are left
    // as they are: each is written before it is read. (Building a fresh estimate and copying
    // it over, groups and all, was a tenth of a one-sample render's time.)
    void start(const RenderSettings& s, int px, int py) {
        key = hash(s.seed, static_cast<std::uint32_t>(px), static_cast<std::uint32_t>(py));
        x = px;
        y = py;
        sum = {};
        n = 0;
        full = 0;
        group_size = 1;
        partial = {};
        partial_n = 0;
        rays = 0;
    }

    // Adds a sample; the groups only when adaptive sampling needs them.
    void add(const Color& c, bool track_variance) {
        sum += c;
        ++n;
        if (!track_variance) return;
        partial += c;
        if (++partial_n < group_size) return;
        groups[full++] = partial;
        partial = {};
        partial_n = 0;
        if (full == kGroups) {
            for (int i = 0; i < kGroups / 2; ++i)
                groups[i] = groups[2 * i] + groups[2 * i + 1];
            full = kGroups / 2;
            group_size *= 2;
        }
    }
    // The variance of one sample as the groups show it: the sample variance of the group
    // means times the group size, averaged over the three channels (0 before two groups).
    double variance() const {
        if (full < 2) return 0;
        Color mean;
        for (int i = 0; i < full; ++i)
            mean += groups[i];
        mean = mean / full;
        double squares = 0;
        for (int i = 0; i < full; ++i) {
            const Color d = groups[i] - mean;
            squares += d.x * d.x + d.y * d.y + d.z * d.z;
        }
        // groups[] hold sums: a mean is sum / group_size, so the variance of the means is
        // squares / group_size^2 / (full - 1), times group_size for one sample's.
        return squares / 3 / (full - 1) / group_size;
    }
};

// Camera sample `index` of the pixel. Sobol' samples come from one pattern per pixel, so that
// any prefix of them is a prefix of one scrambled sequence (the first 2^k a net) and an
// adaptive pixel that stops at n samples has exactly the value of a fixed count of n. The
// other kinds take a pattern per batch of `count` samples from `first`. With one sample per
// pixel, the first is the pixel centre.
Point2 camera_sample(const RenderSettings& s, const PixelEstimate& p, std::uint32_t index,
                     std::uint32_t first, std::uint32_t count, std::uint64_t batch) {
    if (s.samples == 1 && index == 0) return {0.5, 0.5};
    if (s.sampler == SamplerKind::sobol) {
        return sample_2d(s.sampler, hash(p.key, kCameraPattern, 0), index, 0);
    }
    return sample_2d(s.sampler, hash(p.key, kCameraPattern, batch), index - first, count);
}

// Traces the camera samples `first` .. `first + count - 1` of batch `batch` of the pixels
// `active` (at most a block), one packet per sample index; false once the tracer was
// cancelled (the estimates then meaningless).
bool add_samples(const WorldData& w, Tracer& tracer, PixelEstimate* const* active, int n_active,
                 std::uint32_t first, std::uint32_t count, std::uint64_t batch, bool track) {
    Ray rays[kBlockSide * kBlockSide];
    Hit hits[kBlockSide * kBlockSide];
    bool found[kBlockSide * kBlockSide];
    for (std::uint32_t k = first; k < first + count; ++k) {
        for (int i = 0; i < n_active; ++i) {
            const PixelEstimate& p = *active[i];
            const Point2 q = camera_sample(w.settings, p, k, first, count, batch);
            rays[i] = w.camera.ray(p.x + q.x, p.y + q.y);
        }
        closest_hits(w, rays, n_active, hits, found);
        // The lights' patterns follow the camera's: one per batch, or with sobol one
        // progressive sequence per pixel (SampleKey).
        const bool sobol = w.settings.sampler == SamplerKind::sobol;
        const SampleKey slot{0, sobol ? 0 : batch, sobol ? k : k - first, sobol ? 1 : count};
        SampleKey keys[kBlockSide * kBlockSide];
        const Hit* hit_of[kBlockSide * kBlockSide];
        for (int i = 0; i < n_active; ++i) {
            keys[i] = slot;
            keys[i].path = active[i]->key;
            hit_of[i] = found[i] ? &hits[i] : nullptr;
        }
        Color colors[kBlockSide * kBlockSide];
        std::uint64_t traced[kBlockSide * kBlockSide];
        tracer.shade_camera(rays, hit_of, keys, n_active, colors, traced);
        if (tracer.stop_after(n_active)) return false;
        for (int i = 0; i < n_active; ++i) {
            active[i]->add(colors[i], track);
            active[i]->rays += traced[i];
        }
    }
    return true;
}

// The first batch (`samples`) of each pixel of the block at (x0, y0), width x height; false
// once cancelled.
bool first_batch(const WorldData& w, Tracer& tracer, int x0, int y0, int width, int height,
                 PixelEstimate* pixels) {
    PixelEstimate* active[kBlockSide * kBlockSide];
    const int count = width * height;
    for (int i = 0; i < count; ++i) {
        pixels[i].start(w.settings, x0 + i % width, y0 + i / width);
        active[i] = &pixels[i];
    }
    return add_samples(w, tracer, active, count, 0, static_cast<std::uint32_t>(w.settings.samples),
                       0, w.settings.adaptive.has_value());
}

// Adaptive sampling of a block's pixels after their first batch, given each one's prior
// variance: rounds of one batch for every pixel not yet settled, traced as packets. The
// pixels of a block go in step (same count each round), so each batch is one packet per
// sample index; which pixels take part changes nothing in each pixel's own samples. False
// once cancelled.
bool refine(const WorldData& w, Tracer& tracer, PixelEstimate* pixels, const double* prior,
            int count) {
    const RenderSettings& s = w.settings;
    const int limit = s.adaptive->max_samples;
    const double threshold = s.adaptive->threshold;
    // The rays of a plain sample: a camera ray that meets a lit surface, and its shadow rays.
    double plain_rays = 1;
    for (const LightSource& l : w.lights)
        plain_rays += l.samples;
    // The rule (docs/architecture.md, "Adaptive sampling"): the squared error the next batch
    // is expected to remove, per plain sample's worth of rays, against threshold^2. The pooled
    // variance weighs the prior as `samples` samples after the first batch, fading as
    // samples^2 / n.
    const auto settled = [&](const PixelEstimate& p, double pixel_prior) {
        if (p.n >= limit) return true;
        const double n = p.n, n0 = s.samples, b = std::min(s.samples, limit - p.n);
        const double w0 = n0 * n0 / n;
        const double variance = (n * p.variance() + w0 * pixel_prior) / (n + w0);
        const double cost = static_cast<double>(p.rays) / n / plain_rays;
        return (variance / n - variance / (n + b)) / cost <= threshold * threshold;
    };
    PixelEstimate* active[kBlockSide * kBlockSide];
    for (std::uint64_t batch = 1;; ++batch) {
        int n_active = 0;
        for (int i = 0; i < count; ++i) {
            if (!settled(pixels[i], prior[i])) active[n_active++] = &pixels[i];
        }
        if (n_active == 0) return true;
        const auto first = static_cast<std::uint32_t>(active[0]->n);
        const auto batch_count =
            static_cast<std::uint32_t>(std::min(s.samples, limit - active[0]->n));
        if (!add_samples(w, tracer, active, n_active, first, batch_count, batch, true))
            return false;
    }
}

// A quarter of the squared difference of two pixels' means, averaged over the channels: the
// variance of a pixel split evenly between the two colours.
double contrast(const PixelEstimate& a, const PixelEstimate& b) {
    const Color d = a.sum / a.n - b.sum / b.n;
    return (d.x * d.x + d.y * d.y + d.z * d.z) / 12;
}

bool cancelled(const std::atomic<bool>* cancel) {
    return cancel && cancel->load(std::memory_order_relaxed);
}

}  // namespace

bool estimate_area(const WorldData& w, Tracer& tracer, const Region& area,
                   const std::atomic<bool>* cancel, Color* out) {
    constexpr int kSide = kBlockSide;
    PixelEstimate block[kSide * kSide];
    if (!w.settings.adaptive) {
        for (int y = area.y; y < area.y + area.height; y += kSide) {
            if (cancelled(cancel)) return false;
            const int h = std::min(kSide, area.y + area.height - y);
            for (int x = area.x; x < area.x + area.width; x += kSide) {
                const int wd = std::min(kSide, area.x + area.width - x);
                if (!first_batch(w, tracer, x, y, wd, h, block)) return false;
                for (int i = 0; i < wd * h; ++i) {
                    out[(y - area.y + i / wd) * area.width + x - area.x + i % wd] =
                        block[i].sum / block[i].n;
                }
            }
        }
        return true;
    }

    // Adaptive: first the first batches of the area and of a ring of one pixel around it
    // (inside the image), for the neighbourhood priors...
    const int x0 = std::max(0, area.x - 1), y0 = std::max(0, area.y - 1);
    const int x1 = std::min(w.image.width, area.x + area.width + 1);
    const int y1 = std::min(w.image.height, area.y + area.height + 1);
    const int ring_width = x1 - x0;
    std::vector<PixelEstimate> firsts(static_cast<std::size_t>(ring_width) * (y1 - y0));
    for (int y = y0; y < y1; y += kSide) {
        if (cancelled(cancel)) return false;
        const int h = std::min(kSide, y1 - y);
        for (int x = x0; x < x1; x += kSide) {
            const int wd = std::min(kSide, x1 - x);
            if (!first_batch(w, tracer, x, y, wd, h, block)) return false;
            for (int i = 0; i < wd * h; ++i)
                firsts[(y - y0 + i / wd) * ring_width + x - x0 + i % wd] = block[i];
        }
    }
    const auto first_at = [&](int x, int y) -> const PixelEstimate& {
        return firsts[(y - y0) * ring_width + x - x0];
    };
    // ...then each block refines its pixels.
    double prior[kSide * kSide];
    for (int y = area.y; y < area.y + area.height; y += kSide) {
        if (cancelled(cancel)) return false;
        const int h = std::min(kSide, area.y + area.height - y);
        for (int x = area.x; x < area.x + area.width; x += kSide) {
            const int wd = std::min(kSide, area.x + area.width - x);
            for (int i = 0; i < wd * h; ++i) {
                const int px = x + i % wd, py = y + i / wd;
                block[i] = first_at(px, py);
                prior[i] = 0;
                for (int ny = std::max(y0, py - 1); ny <= std::min(y1 - 1, py + 1); ++ny) {
                    for (int nx = std::max(x0, px - 1); nx <= std::min(x1 - 1, px + 1); ++nx) {
                        if (nx == px && ny == py) continue;
                        const PixelEstimate& q = first_at(nx, ny);
                        prior[i] = std::max({prior[i], q.variance(), contrast(block[i], q)});
                    }
                }
            }
            if (!refine(w, tracer, block, prior, wd * h)) return false;
            for (int i = 0; i < wd * h; ++i) {
                out[(y - area.y + i / wd) * area.width + x - area.x + i % wd] =
                    block[i].sum / block[i].n;
            }
        }
    }
    return true;
}

}  // namespace tessera::detail
