// Transcendental functions built from + - * / and exact operations only, so that they give the
// same bits on every x86-64 (and any IEEE-754) machine. glibc picks its pow, sin and cos at
// load time by CPU feature (an FMA variant where the CPU has FMA), and those variants are
// allowed to round differently: a farm of mixed machines would then disagree on a pixel.
//
// exp and log are table-driven (the usual reduction to a small interval around one of 64
// points, then a short polynomial), because pow runs for every lit light sample of a shiny
// surface. Their tables are computed by the compiler with the slow series below, in IEEE
// double arithmetic, so they too are the same everywhere.
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

namespace tessera::detail {

namespace portable {

inline constexpr double kLn2 = 6.93147180559945309417e-01;
// ln 2 / 64 split in two: k * kLn2By64Hi is exact for |k| < 2^20.
inline constexpr double kLn2By64Hi = 6.93147180369123816490e-01 / 64;
inline constexpr double kLn2By64Lo = 1.90821492927058770002e-10 / 64;

// e^r for |r| <= 0.7 by its Taylor series to r^22 (truncation below 1e-23): slow, for tables.
constexpr double exp_series(double r) {
    double term = 1, sum = 1;
    for (int n = 1; n <= 22; ++n) {
        term = term * r / n;
        sum += term;
    }
    return sum;
}

// ln v for v in [0.5, 2] by the atanh series (|f| <= 1/3, to f^41): slow, for tables.
constexpr double log_series(double v) {
    const double f = (v - 1) / (v + 1), f2 = f * f;
    double power = f, sum = 0;
    for (int n = 1; n <= 41; n += 2) {
        sum += power / n;
        power *= f2;
    }
    return 2 * sum;
}

struct Tables {
    std::array<double, 64> exp2_frac{};  // 2^(j/64)
    std::array<double, 64> inv_c{};      // 1 / c_j for c_j = 1 + (j + 0.5) / 64, rounded
    std::array<double, 64> log_c{};      // -ln(inv_c[j]): exact for the rounded inverse
};

inline constexpr Tables kTables = [] {
    Tables t;
    for (int j = 0; j < 64; ++j) {
        // 2^(j/64) = (2^(1/64))^j would compound rounding; e^(j ln2 / 64) is one series.
        t.exp2_frac[j] = exp_series(j * kLn2By64Hi + j * kLn2By64Lo);
        t.inv_c[j] = 1 / (1 + (j + 0.5) / 64);
        t.log_c[j] = -log_series(t.inv_c[j]);
    }
    return t;
}();

// 2^k for a normal result, built from its bits (ldexp is a library call).
inline double power_of_two(int k) {
    return std::bit_cast<double>(static_cast<std::uint64_t>(k + 1023) << 52);
}

// x rounded to the nearest integer, halves away from zero (nearbyint is a library call).
inline std::int64_t round_to_int(double x) {
    return static_cast<std::int64_t>(x + (x < 0 ? -0.5 : 0.5));
}

}  // namespace portable

// e^x: x = (64 e + j) ln2/64 + r with |r| <= ln2/128, e^x = 2^e 2^(j/64) e^r, and e^r by its
// Taylor series to r^6 (relative error below 1e-17).
inline double portable_exp(double x) {
    using namespace portable;
    if (!(x > -745)) return x != x ? x : 0.0;  // NaN stays NaN; underflow to 0
    if (x > 709.7) return HUGE_VAL;
    const std::int64_t k = round_to_int(x * (64 / kLn2));
    const double kd = static_cast<double>(k);
    const double r = (x - kd * kLn2By64Hi) - kd * kLn2By64Lo;
    const double p =
        1 + r * (1 + r * (1.0 / 2 + r * (1.0 / 6 + r * (1.0 / 24 + r * (1.0 / 120 + r / 720)))));
    const int j = static_cast<int>(k & 63);
    const int e = static_cast<int>((k - j) / 64);
    const double scaled = kTables.exp2_frac[j] * p;
    return e > -1022 && e < 1024 ? scaled * power_of_two(e) : std::ldexp(scaled, e);
}

// ln x for x > 0: x = m 2^e with m in [1, 2), m = c_j (1 + r) for the c_j nearest below,
// ln x = e ln2 + ln c_j + ln(1 + r) with |r| < 1/128, the last by its series to r^8.
inline double portable_log(double x) {
    using namespace portable;
    if (!(x > 0)) return x == 0 ? -HUGE_VAL : NAN;
    if (x == HUGE_VAL) return x;
    int e = 0;
    auto bits = std::bit_cast<std::uint64_t>(x);
    if ((bits >> 52) == 0) {  // subnormal: scale into the normal range first
        bits = std::bit_cast<std::uint64_t>(x * 0x1p64);
        e = -64;
    }
    e += static_cast<int>(bits >> 52) - 1023;
    const double m = std::bit_cast<double>((bits & 0x000fffffffffffffull) | (1023ull << 52));
    const int j = static_cast<int>((bits >> 46) & 63);  // the top 6 bits of the fraction
    const double r = m * kTables.inv_c[j] - 1;
    const double log1p_r =
        r * (1 - r * (1.0 / 2 -
                      r * (1.0 / 3 -
                           r * (1.0 / 4 - r * (1.0 / 5 - r * (1.0 / 6 - r * (1.0 / 7 - r / 8)))))));
    return e * kLn2 + (kTables.log_c[j] + log1p_r);
}

// x^n for a whole n >= 1 by repeated squaring: log2(n) squarings and at most as many products,
// with a relative error below n ulps (each squaring doubles the error so far). Shininess is
// a whole number as a rule, and this is a few products where exp(n log x) is two table
// lookups and two polynomials: whitted.json at 1920x1080 renders 5% faster.
inline double whole_power(double x, std::uint32_t n) {
    double result = 1;
    for (;;) {
        if (n & 1) result *= x;
        n >>= 1;
        if (n == 0) return result;
        x *= x;
    }
}

// x^y for x >= 0 (the Phong highlight's (R.V)^shininess, the sRGB curve).
inline double portable_pow(double x, double y) {
    if (x == 1 || y == 0) return 1;
    if (x == 0) return y > 0 ? 0.0 : HUGE_VAL;
    // Whole exponents up to 2^16: an error below 2^16 ulps, still 2^-13 of a float's ulp.
    if (y >= 1 && y <= 65536 && y == static_cast<double>(static_cast<std::uint32_t>(y))) {
        return whole_power(x, static_cast<std::uint32_t>(y));
    }
    return portable_exp(y * portable_log(x));
}

// Sine and cosine of an angle in degrees. The reduction to [-45, 45] degrees is exact (fmod and
// multiples of 90 are exact), so multiples of 90 degrees give exactly 0 and +-1.
inline void portable_sincos_degrees(double degrees, double& s, double& c) {
    double a = std::fmod(degrees, 360.0);  // exact
    if (a < 0) a += 360;
    const double quadrant = static_cast<double>(portable::round_to_int(a / 90));
    const double r = (a - 90 * quadrant) * (3.14159265358979323846 / 180);  // |r| <= pi/4
    const double r2 = r * r;
    double sin_r = r, cos_r = 1, term_s = r, term_c = 1;
    for (int n = 1; n <= 10; ++n) {
        term_s = -term_s * r2 / ((2 * n) * (2 * n + 1));
        term_c = -term_c * r2 / ((2 * n - 1) * (2 * n));
        sin_r += term_s;
        cos_r += term_c;
    }
    switch (static_cast<int>(quadrant) & 3) {
        case 0:
            s = sin_r;
            c = cos_r;
            break;
        case 1:
            s = cos_r;
            c = -sin_r;
            break;
        case 2:
            s = -sin_r;
            c = -cos_r;
            break;
        default:
            s = -cos_r;
            c = sin_r;
            break;
    }
}

}  // namespace tessera::detail
