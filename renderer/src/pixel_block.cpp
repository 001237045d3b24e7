#include "pixel_block.h"

#include <algorithm>
#include <cmath>

#include "hash.h"
#include "intersect.h"
#include "sampler.h"

namespace tessera::detail {
namespace {

// Label of the camera sample patterns among a pixel's keys.
constexpr std::uint64_t kCameraPattern = 0xca3e7aull;

double luminance(const Color& c) {
    return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
}

// One pixel's running estimate: the sum of its samples and Welford's running variance of
// their luminance.
struct PixelEstimate {
    std::uint64_t key = 0;  // from the seed and the pixel: the root of all its random choices
    int x = 0, y = 0;
    Color sum;
    int n = 0;
    double mean = 0, m2 = 0;

    // Adds a sample; the variance only when adaptive sampling needs it.
    void add(const Color& c, bool track_variance) {
        sum += c;
        ++n;
        if (!track_variance) return;
        const double l = luminance(c), delta = l - mean;
        mean += delta / n;
        m2 += delta * (l - mean);
    }
    double standard_error() const { return std::sqrt(m2 / (n - 1) / n); }
};

// Point k of the pixel's camera pattern of `count` samples in `batch`; with one sample per
// batch, the first batch is the pixel centre.
Point2 camera_sample(const RenderSettings& s, const PixelEstimate& p, std::uint64_t batch,
                     std::uint32_t k, std::uint32_t count) {
    if (s.samples == 1 && batch == 0) return {0.5, 0.5};
    return sample_2d(s.sampler, hash(p.key, kCameraPattern, batch), k, count);
}

}  // namespace

void estimate_block(const WorldData& w, Tracer& tracer, int x0, int y0, int width, int height,
                    Color* out) {
    const RenderSettings& s = w.settings;
    const int count = width * height;
    PixelEstimate pixels[kBlockSide * kBlockSide];
    for (int i = 0; i < count; ++i) {
        PixelEstimate& p = pixels[i];
        p.x = x0 + i % width;
        p.y = y0 + i / width;
        p.key = hash(s.seed, static_cast<std::uint32_t>(p.x), static_cast<std::uint32_t>(p.y));
    }
    // The first batch, one packet per sample index.
    const auto first = static_cast<std::uint32_t>(s.samples);
    Ray rays[kBlockSide * kBlockSide];
    Hit hits[kBlockSide * kBlockSide];
    bool found[kBlockSide * kBlockSide];
    for (std::uint32_t k = 0; k < first; ++k) {
        for (int i = 0; i < count; ++i) {
            const Point2 q = camera_sample(s, pixels[i], 0, k, first);
            rays[i] = w.camera.ray(pixels[i].x + q.x, pixels[i].y + q.y);
        }
        closest_hits(w, rays, count, hits, found);
        for (int i = 0; i < count; ++i) {
            PixelEstimate& p = pixels[i];
            p.add(tracer.shade_camera(rays[i], found[i] ? &hits[i] : nullptr,
                                      hash(p.key, static_cast<std::uint64_t>(p.n))),
                  s.adaptive.has_value());
        }
    }
    // Adaptive sampling goes on pixel by pixel: each stops at its own count.
    if (s.adaptive) {
        const int limit = s.adaptive->max_samples;
        for (int i = 0; i < count; ++i) {
            PixelEstimate& p = pixels[i];
            for (std::uint64_t batch = 1;
                 p.n < limit && !(p.n >= 2 && p.standard_error() <= s.adaptive->threshold);
                 ++batch) {
                const auto batch_count =
                    static_cast<std::uint32_t>(std::min(s.samples, limit - p.n));
                for (std::uint32_t k = 0; k < batch_count; ++k) {
                    const Point2 q = camera_sample(s, p, batch, k, batch_count);
                    p.add(tracer.trace_camera(w.camera.ray(p.x + q.x, p.y + q.y),
                                              hash(p.key, static_cast<std::uint64_t>(p.n))),
                          true);
                }
            }
        }
    }
    for (int i = 0; i < count; ++i)
        out[i] = pixels[i].sum / pixels[i].n;
}

}  // namespace tessera::detail
