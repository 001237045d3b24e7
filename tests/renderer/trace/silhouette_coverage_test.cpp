// Pixel coverage of a sphere's silhouette against the exact area of the projected disk in each
// pixel. A sphere of radius r on the camera's axis at distance d is seen as a disk: its tangent
// rays form a circular cone of half-angle asin(r / d), which meets the image plane (at distance
// 1) in a circle of radius r / sqrt(d^2 - r^2). The sphere is lit by ambient only (colour 1)
// against a black background, so a pixel's value is the fraction of its samples that hit it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "tessera/render.h"
#include "tessera/world.h"

namespace tessera {
namespace {

constexpr int kWidth = 24, kHeight = 24;
constexpr double kFov = 40, kDistance = 6, kRadius = 1;

// Integral of sqrt(R^2 - x^2) dx.
double half_chord_integral(double x, double r) {
    x = std::clamp(x, -r, r);
    return (x * std::sqrt(r * r - x * x) + r * r * std::asin(x / r)) / 2;
}

// Exact area of the disk of radius r at the origin inside [x0, x1] x [y0, y1]: the integral
// over x of the length of the chord clipped to [y0, y1], taken piecewise between the x where
// the circle crosses y0 or y1, on each piece a constant or +-sqrt(r^2 - x^2) term.
double disk_in_rect(double r, double x0, double x1, double y0, double y1) {
    std::vector<double> cuts{x0, x1};
    for (double y : {y0, y1}) {
        if (std::abs(y) < r) {
            const double x = std::sqrt(r * r - y * y);
            cuts.push_back(x);
            cuts.push_back(-x);
        }
    }
    cuts.push_back(r);
    cuts.push_back(-r);
    std::sort(cuts.begin(), cuts.end());
    double area = 0;
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
        const double a = std::max(cuts[i], x0), b = std::min(cuts[i + 1], x1);
        if (b <= a || b <= -r || a >= r) continue;
        const double mid = (a + b) / 2, s = std::sqrt(r * r - mid * mid);
        const bool top_is_circle = s<y1, bottom_is_circle = -s> y0;
        if ((top_is_circle ? s : y1) <= (bottom_is_circle ? -s : y0)) continue;  // empty
        const double chord = half_chord_integral(b, r) - half_chord_integral(a, r);
        area += top_is_circle ? chord : y1 * (b - a);
        area -= bottom_is_circle ? -chord : y0 * (b - a);
    }
    return area;
}

Scene disk_scene(SamplerKind sampler, int samples) {
    Scene s;
    s.image = {kWidth, kHeight};
    s.camera.position = {0, 0, -kDistance};
    s.camera.look_at = {0, 0, 0};
    s.camera.fov = kFov;
    s.render.samples = samples;
    s.render.sampler = sampler;
    s.render.seed = 77;
    s.ambient = {1, 1, 1};
    Material m;
    m.diffuse = 0;
    s.objects.push_back(Sphere{{0, 0, 0}, kRadius, m});
    return s;
}

// Per pixel, the exact covered fraction.
std::vector<double> exact_coverage() {
    // Raster units: the image plane at distance 1 is 2 tan(fov / 2) high over kHeight pixels.
    const double per_pixel = 2 * std::tan(kFov / 2 * std::numbers::pi / 180) / kHeight;
    const double r = kRadius / std::sqrt(kDistance * kDistance - kRadius * kRadius) / per_pixel;
    std::vector<double> out;
    for (int j = 0; j < kHeight; ++j) {
        for (int i = 0; i < kWidth; ++i) {
            const double x0 = i - kWidth / 2.0, y0 = kHeight / 2.0 - (j + 1);
            out.push_back(disk_in_rect(r, x0, x0 + 1, y0, y0 + 1));
        }
    }
    return out;
}

TEST(SilhouetteCoverage, ExactAreaAddsUpToTheDisk) {
    // The per-pixel areas of a disk inside the image sum to pi r^2 (a check of disk_in_rect).
    double sum = 0;
    for (double a : exact_coverage())
        sum += a;
    const double per_pixel = 2 * std::tan(kFov / 2 * std::numbers::pi / 180) / kHeight;
    const double r = kRadius / std::sqrt(kDistance * kDistance - kRadius * kRadius) / per_pixel;
    ASSERT_LT(r, kWidth / 2.0);
    EXPECT_NEAR(sum, std::numbers::pi * r * r, 1e-9 * r * r);
}

// Over the pixels the silhouette crosses (0 < exact < 1): the mean of the errors is within four
// standard errors of 0 (the samples are unbiased), and their mean square is at most what
// independent samples give, sum p (1 - p) / N over those pixels, with four standard errors of
// slack. For random samples that is the expected value; one jittered point per cell of equal
// area never has more variance than independent points; a scrambled Sobol' net could in theory
// have up to twice as much (Owen 1997) but along a smooth edge has far less, so all three are
// held to the bound of independent samples.
void expect_coverage(SamplerKind sampler, int samples) {
    const World world(disk_scene(sampler, samples));
    RenderOptions options;
    options.threads = 1;
    const RenderResult r = render(world, options);
    const std::vector<double> exact = exact_coverage();
    double error_sum = 0, square_sum = 0, variance_sum = 0;
    int edge = 0;
    for (int j = 0; j < kHeight; ++j) {
        for (int i = 0; i < kWidth; ++i) {
            const double p = exact[static_cast<std::size_t>(j) * kWidth + i];
            const double got = r.image.at(i, j).x;
            if (p <= 0 || p >= 1) {
                EXPECT_EQ(got, p) << i << "," << j;  // fully inside or outside: exact
                continue;
            }
            ++edge;
            error_sum += got - p;
            square_sum += (got - p) * (got - p);
            variance_sum += p * (1 - p) / samples;
        }
    }
    ASSERT_GT(edge, 20);
    const double mean_variance = variance_sum / edge;
    EXPECT_NEAR(error_sum / edge, 0, 4 * std::sqrt(mean_variance / edge));
    // The mean square of `edge` squared errors with variance v each: its standard error is at
    // most about v sqrt(2 / edge) (Gaussian errors; coverage errors are lighter-tailed).
    EXPECT_LE(square_sum / edge, mean_variance * (1 + 4 * std::sqrt(2.0 / edge)));
    std::printf("sampler %d, %d spp: RMSE over %d edge pixels %.4g (independent samples: %.4g)\n",
                static_cast<int>(sampler), samples, edge, std::sqrt(square_sum / edge),
                std::sqrt(mean_variance));
}

TEST(SilhouetteCoverage, Random) {
    expect_coverage(SamplerKind::random, 256);
}
TEST(SilhouetteCoverage, Stratified) {
    expect_coverage(SamplerKind::stratified, 256);
}
TEST(SilhouetteCoverage, Sobol) {
    expect_coverage(SamplerKind::sobol, 256);
}

}  // namespace
}  // namespace tessera
