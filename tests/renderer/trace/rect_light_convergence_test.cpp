// Light from a rectangle on a diffuse plane, against its closed form, and how fast each sampler
// converges to it. With no fall-off, a point under the light receives intensity times the
// light's area-average of the cosine at the receiver, h / sqrt(h^2 + x^2 + y^2) for the
// light's point (x, y) relative to the receiver at height h below it; the integral of
// 1 / sqrt(h^2 + x^2 + y^2) over a rectangle has the antiderivative F below.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tessera/world.h"
#include "trace/hash.h"
#include "trace/shading.h"

namespace tessera::detail {
namespace {

constexpr double kHeight = 1.5;          // light plane above the floor
constexpr double kX0 = -0.6, kX1 = 1.4;  // the light, relative to the receiver
constexpr double kZ0 = 0.3, kZ1 = 1.1;   // (the receiver is at the origin)
constexpr double kIntensity = 1, kDiffuse = 1;

// d^2 F / dx dy = 1 / sqrt(h^2 + x^2 + y^2).
double antiderivative(double x, double y, double h) {
    const double r = std::sqrt(h * h + x * x + y * y);
    return x * std::log(y + r) + y * std::log(x + r) - h * std::atan(x * y / (h * r));
}

double exact_irradiance() {
    const double h = kHeight;
    const double integral = antiderivative(kX1, kZ1, h) - antiderivative(kX0, kZ1, h) -
                            antiderivative(kX1, kZ0, h) + antiderivative(kX0, kZ0, h);
    const double area = (kX1 - kX0) * (kZ1 - kZ0);
    return kIntensity * kDiffuse * h * integral / area;
}

Scene rect_light_scene(SamplerKind sampler, int samples) {
    Scene s;
    s.render.sampler = sampler;
    Material m;
    m.diffuse = kDiffuse;
    s.objects.push_back(tessera::Plane{{0, 0, 0}, {0, 1, 0}, m});
    RectLight light;
    light.corner = {kX0, kHeight, kZ0};
    light.edge_u = {kX1 - kX0, 0, 0};
    light.edge_v = {0, 0, kZ1 - kZ0};
    light.intensity = kIntensity;
    light.samples = samples;
    s.lights.push_back(light);
    return s;
}

// The receiver's colour averaged over `camera_samples` camera samples of one batch, each with
// `light_samples` shadow rays (their shares of one pattern, SampleKey), over `trials`
// independent patterns (trial t keyed by hash(seed, t)): the RMSE against `exact`, and the
// mean in `mean` when asked. One camera sample is one light pattern of `light_samples` points.
double rmse(SamplerKind sampler, int camera_samples, int light_samples, int trials, double exact,
            std::uint64_t seed, double* mean = nullptr) {
    const World world(rect_light_scene(sampler, light_samples));
    RenderStats stats;
    Tracer tracer(world.data(), stats);
    const Ray down{{0, 3, 0}, {0, -1, 0}};  // hits the receiver at the origin
    double squares = 0, sum = 0;
    for (int t = 0; t < trials; ++t) {
        double v = 0;
        for (int k = 0; k < camera_samples; ++k) {
            const SampleKey key{hash(seed, static_cast<std::uint64_t>(t)), 0,
                                static_cast<std::uint32_t>(k),
                                static_cast<std::uint32_t>(camera_samples)};
            v += tracer.trace_camera(down, key).x;
        }
        v /= camera_samples;
        sum += v;
        squares += (v - exact) * (v - exact);
    }
    if (mean) *mean = sum / trials;
    return std::sqrt(squares / trials);
}

// Least-squares slope of log RMSE against log samples.
double slope(const std::vector<double>& samples, const std::vector<double>& errors) {
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
        mx += std::log(samples[i]);
        my += std::log(errors[i]);
    }
    mx /= samples.size();
    my /= samples.size();
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const double dx = std::log(samples[i]) - mx;
        sxy += dx * (std::log(errors[i]) - my);
        sxx += dx * dx;
    }
    return sxy / sxx;
}

constexpr int kTrials = 512;

// The statistical slack of a slope measured from RMSEs over kTrials trials: an RMSE over K
// independent trials has a relative standard error of about 1 / sqrt(2 K) (for errors of any
// shape with finite kurtosis, near enough), so its log about the same; the least-squares slope
// over points x_i has standard error sigma / sqrt(sum (x_i - mean)^2). Four of those.
double slope_slack(const std::vector<double>& samples) {
    double mx = 0;
    for (double n : samples)
        mx += std::log(n);
    mx /= samples.size();
    double sxx = 0;
    for (double n : samples)
        sxx += (std::log(n) - mx) * (std::log(n) - mx);
    return 4 / std::sqrt(2.0 * kTrials) / std::sqrt(sxx);
}

struct Curve {
    std::vector<double> samples, errors;
};

Curve measure(SamplerKind sampler) {
    const double exact = exact_irradiance();
    Curve c;
    for (int n = 4; n <= 256; n *= 2) {
        c.samples.push_back(n);
        c.errors.push_back(rmse(sampler, 1, n, kTrials, exact, 0x5eedu));
    }
    return c;
}

TEST(RectLightConvergence, ClosedFormMatchesADenseMidpointSum) {
    // The antiderivative, checked against a 1000 x 1000 midpoint sum of the cosine (error of
    // order (cell size)^2, far below the 1e-6 asked).
    const int n = 1000;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            const double x = kX0 + (i + 0.5) * (kX1 - kX0) / n;
            const double z = kZ0 + (j + 0.5) * (kZ1 - kZ0) / n;
            sum += kHeight / std::sqrt(kHeight * kHeight + x * x + z * z);
        }
    }
    EXPECT_NEAR(exact_irradiance(), kIntensity * kDiffuse * sum / n / n, 1e-6);
}

TEST(RectLightConvergence, RandomFallsAtLeastAsOneOverRootN) {
    const Curve c = measure(SamplerKind::random);
    const double s = slope(c.samples, c.errors);
    RecordProperty("slope", std::to_string(s));
    std::printf("random: slope %.3f, RMSE %.3g at 4 to %.3g at 256\n", s, c.errors.front(),
                c.errors.back());
    EXPECT_LE(s, -0.5 + slope_slack(c.samples));
}

TEST(RectLightConvergence, StratifiedFallsFaster) {
    const Curve c = measure(SamplerKind::stratified);
    const double s = slope(c.samples, c.errors);
    RecordProperty("slope", std::to_string(s));
    std::printf("stratified: slope %.3f, RMSE %.3g at 4 to %.3g at 256\n", s, c.errors.front(),
                c.errors.back());
    EXPECT_LE(s, -0.75);
}

TEST(RectLightConvergence, SobolFallsFaster) {
    const Curve c = measure(SamplerKind::sobol);
    const double s = slope(c.samples, c.errors);
    RecordProperty("slope", std::to_string(s));
    std::printf("sobol: slope %.3f, RMSE %.3g at 4 to %.3g at 256\n", s, c.errors.front(),
                c.errors.back());
    EXPECT_LE(s, -0.75);
}

TEST(RectLightConvergence, OnePixelsCameraSamplesShareOneStratifiedLightPattern) {
    // One shadow ray per camera sample: the light's samples of all of a pixel's camera samples
    // are stratified together, so the error falls as fast as one pattern of that many points
    // (independent patterns per camera sample would give the slope -0.5 of random points).
    const double exact = exact_irradiance();
    for (SamplerKind sampler : {SamplerKind::stratified, SamplerKind::sobol}) {
        Curve c;
        for (int n = 4; n <= 256; n *= 2) {
            c.samples.push_back(n);
            c.errors.push_back(rmse(sampler, n, 1, kTrials, exact, 0xc0ffeeu));
        }
        const double s = slope(c.samples, c.errors);
        std::printf("%s, 1 shadow ray a camera sample: slope %.3f\n",
                    sampler == SamplerKind::sobol ? "sobol" : "stratified", s);
        EXPECT_LE(s, -0.75) << static_cast<int>(sampler);
    }
}

TEST(RectLightConvergence, SharedPatternsAreUnbiased) {
    // 16 camera samples of 3 shadow rays each (48-point patterns, not a power of two), and the
    // random sampler alike: the mean over trials is within four standard errors of the exact.
    const double exact = exact_irradiance();
    for (SamplerKind sampler : {SamplerKind::random, SamplerKind::stratified, SamplerKind::sobol}) {
        double mean = 0;
        const double e = rmse(sampler, 16, 3, kTrials, exact, 0xc0ffeeu, &mean);
        EXPECT_NEAR(mean, exact, 4 * e / std::sqrt(double(kTrials))) << static_cast<int>(sampler);
    }
}

TEST(RectLightConvergence, EverySamplerIsUnbiased) {
    // The mean over trials of each sampler's estimate at 16 samples is within four standard
    // errors (its RMSE over sqrt(trials)) of the closed form.
    const double exact = exact_irradiance();
    for (SamplerKind sampler : {SamplerKind::random, SamplerKind::stratified, SamplerKind::sobol}) {
        double mean = 0;
        const double standard_error =
            rmse(sampler, 1, 16, kTrials, exact, 0xb1a5u, &mean) / std::sqrt(double(kTrials));
        EXPECT_NEAR(mean, exact, 4 * standard_error) << static_cast<int>(sampler);
    }
}

}  // namespace
}  // namespace tessera::detail
