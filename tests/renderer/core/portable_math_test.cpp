// The portable transcendentals agree with the C library to within a few ulps, and are exact
// where geometry wants exact answers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "core/portable_math.h"

namespace tessera::detail {
namespace {

double relative_error(double got, double want) {
    return want == 0 ? std::fabs(got) : std::fabs(got - want) / std::fabs(want);
}

TEST(PortableMath, ExpAndLogAgreeWithTheLibrary) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-700, 700);
    for (int i = 0; i < 100000; ++i) {
        const double x = u(rng);
        // Table entry, polynomial, product: a few roundings, 4 ulps at most.
        ASSERT_LT(relative_error(portable_exp(x), std::exp(x)), 4 * 2.3e-16) << x;
    }
    for (int i = 0; i < 100000; ++i) {
        const double x = std::exp(std::uniform_real_distribution<double>(-690, 690)(rng));
        ASSERT_LT(std::fabs(portable_log(x) - std::log(x)),
                  4e-16 * std::max(1.0, std::fabs(std::log(x))))
            << x;
    }
    EXPECT_EQ(portable_log(1.0), 0.0);
    EXPECT_EQ(portable_exp(0.0), 1.0);
    EXPECT_EQ(portable_exp(-1000), 0.0);
}

TEST(PortableMath, PowOverTheHighlightRange) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> base(0, 1), exponent(0.1, 1000);
    for (int i = 0; i < 100000; ++i) {
        const double x = base(rng), y = exponent(rng);
        const double want = std::pow(x, y);
        if (want < 1e-300) continue;  // deep in the subnormals, relative error means little
        // exp(y log x) turns log's absolute error (a few ulps of max(|log x|, log 2), as m 2^e
        // is split) times y into the result's relative error.
        const double bound = 1e-15 * (1 + y * std::max(std::fabs(std::log(x)), std::log(2.0)));
        ASSERT_LT(relative_error(portable_pow(x, y), want), bound) << x << "^" << y;
    }
    // Whole exponents go by repeated squaring: below n ulps of error.
    for (int i = 0; i < 100000; ++i) {
        const double x = base(rng);
        const auto n = static_cast<std::uint32_t>(1 + rng() % (i % 2 ? 1000 : 65536));
        const double want = std::pow(x, n);
        if (want < 1e-300) continue;
        ASSERT_LT(relative_error(portable_pow(x, n), want), (n + 2) * 2.3e-16) << x << "^" << n;
    }
    EXPECT_EQ(portable_pow(0.5, 3), 0.125);
    EXPECT_EQ(portable_pow(3, 4), 81.0);
    EXPECT_EQ(portable_pow(2, 1000), 0x1p1000);
    EXPECT_EQ(portable_pow(0, 32), 0.0);
    EXPECT_EQ(portable_pow(1, 32), 1.0);
    EXPECT_EQ(portable_pow(0.5, 0), 1.0);
}

TEST(PortableMath, SinCosOfDegreesExactAtRightAngles) {
    double s, c;
    for (double a : {0.0, 90.0, 180.0, 270.0, 360.0, -90.0, 450.0, -720.0}) {
        portable_sincos_degrees(a, s, c);
        EXPECT_EQ(s, std::round(std::sin(a * M_PI / 180))) << a;
        EXPECT_EQ(c, std::round(std::cos(a * M_PI / 180))) << a;
    }
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1000, 1000);
    for (int i = 0; i < 100000; ++i) {
        const double a = u(rng);
        portable_sincos_degrees(a, s, c);
        ASSERT_NEAR(s, std::sin(a * M_PI / 180), 1e-14) << a;
        ASSERT_NEAR(c, std::cos(a * M_PI / 180), 1e-14) << a;
    }
}

}  // namespace
}  // namespace tessera::detail
