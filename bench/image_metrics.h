// Error metrics of a linear float image against a reference of the same size: what the
// speed-against-accuracy chart (bench/accuracy.py) puts on its y axis.
#pragma once

#include <cstddef>

#include "tessera/image.h"

namespace tessera::bench {

// The epsilon of relative MSE: it keeps black reference pixels from dominating the mean.
inline constexpr double kRelMseEpsilon = 1e-2;

struct ErrorMetrics {
    double rmse = 0;    // sqrt of the mean of (test - ref)^2 over every pixel and channel
    double relmse = 0;  // mean of (test - ref)^2 / (ref^2 + kRelMseEpsilon), same values
    double p99 = 0;     // 99th percentile (nearest rank) of the per-pixel error, where a
                        // pixel's error is the RMS of its three channels' differences
    std::size_t pixels = 0;
};

// The metrics of `test` against `reference`; both must have the same size (else it throws
// std::invalid_argument). Sums are taken in double, in pixel order.
ErrorMetrics compare_images(const Image& test, const Image& reference);

// The image mirrored left for right (POV-Ray is left-handed: its image of the same
// coordinates is ours mirrored).
Image mirrored(const Image& image);

}  // namespace tessera::bench
