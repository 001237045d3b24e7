#include "image_metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace tessera::bench {

ErrorMetrics compare_images(const Image& test, const Image& reference) {
    if (test.width() != reference.width() || test.height() != reference.height()) {
        throw std::invalid_argument("images of different sizes");
    }
    ErrorMetrics m;
    m.pixels = test.pixel_count();
    if (m.pixels == 0) return m;
    std::vector<double> pixel_error(m.pixels);
    double squared = 0, relative = 0;
    const float* t = test.data();
    const float* r = reference.data();
    for (std::size_t p = 0; p < m.pixels; ++p) {
        double pixel = 0;
        for (int c = 0; c < 3; ++c) {
            const double ref = r[3 * p + c];
            const double d = static_cast<double>(t[3 * p + c]) - ref;
            pixel += d * d;
            relative += d * d / (ref * ref + kRelMseEpsilon);
        }
        squared += pixel;
        pixel_error[p] = std::sqrt(pixel / 3);
    }
    const double values = 3.0 * static_cast<double>(m.pixels);
    m.rmse = std::sqrt(squared / values);
    m.relmse = relative / values;
    // Nearest rank: the smallest error that at least 99% of the pixels do not exceed.
    const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(m.pixels)));
    const auto nth =
        pixel_error.begin() + static_cast<std::ptrdiff_t>(std::max<std::size_t>(rank, 1) - 1);
    std::nth_element(pixel_error.begin(), nth, pixel_error.end());
    m.p99 = *nth;
    return m;
}

Image mirrored(const Image& image) {
    Image out(image.width(), image.height());
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x)
            out.set(image.width() - 1 - x, y, image.at(x, y));
    return out;
}

}  // namespace tessera::bench
