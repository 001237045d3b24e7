// The error metrics of the speed-against-accuracy chart against values worked by hand.
#include "image_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace tessera::bench {
namespace {

TEST(ImageMetrics, IdenticalImagesHaveNoError) {
    Image a(3, 2);
    a.set(1, 1, {0.5, 0.25, 2});
    const ErrorMetrics m = compare_images(a, a);
    EXPECT_EQ(m.rmse, 0);
    EXPECT_EQ(m.relmse, 0);
    EXPECT_EQ(m.p99, 0);
    EXPECT_EQ(m.pixels, 6u);
}

TEST(ImageMetrics, RmseRelMseAndP99ByHand) {
    // 100 pixels, reference 0.5 everywhere; one pixel off by 0.3 in red only, and every other
    // pixel off by 0.03 in all channels.
    Image ref(10, 10), test(10, 10);
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 10; ++x) {
            ref.set(x, y, {0.5, 0.5, 0.5});
            test.set(x, y, {0.53, 0.53, 0.53});
        }
    test.set(4, 7, {0.8, 0.5, 0.5});
    const ErrorMetrics m = compare_images(test, ref);
    // Squared differences: 99 pixels * 3 * 0.03^2 + 0.3^2, over 300 values (floats: 1e-6).
    const double squares = 99 * 3 * 0.0009 + 0.09;
    EXPECT_NEAR(m.rmse, std::sqrt(squares / 300), 1e-6);
    EXPECT_NEAR(m.relmse, squares / (0.25 + kRelMseEpsilon) / 300, 1e-6);
    // Pixel errors: 99 of 0.03, one of sqrt(0.09 / 3) = 0.173; the 99th of 100 is 0.03.
    EXPECT_NEAR(m.p99, 0.03, 1e-6);
}

TEST(ImageMetrics, P99SeesTheWorstPercent) {
    // 2 of 100 pixels far off: the 99th-percentile pixel is one of them.
    Image ref(10, 10), test(10, 10);
    test.set(0, 0, {1, 1, 1});
    test.set(9, 9, {1, 1, 1});
    EXPECT_NEAR(compare_images(test, ref).p99, 1, 1e-12);
}

TEST(ImageMetrics, RefusesImagesOfDifferentSizes) {
    EXPECT_THROW(compare_images(Image(2, 2), Image(2, 3)), std::invalid_argument);
}

TEST(ImageMetrics, MirroredSwapsLeftAndRight) {
    Image a(3, 1);
    a.set(0, 0, {1, 0, 0});
    a.set(2, 0, {0, 0, 1});
    const Image m = mirrored(a);
    EXPECT_EQ(m.at(0, 0), (Color{0, 0, 1}));
    EXPECT_EQ(m.at(1, 0), (Color{0, 0, 0}));
    EXPECT_EQ(m.at(2, 0), (Color{1, 0, 0}));
}

}  // namespace
}  // namespace tessera::bench
