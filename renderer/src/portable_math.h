// Transcendental functions built from + - * / and exact operations only, so that they give the
// same bits on every x86-64 (and any IEEE-754) machine. glibc picks its pow, sin and cos at
// load time by CPU feature (an FMA variant where the CPU has FMA), and those variants are
// allowed to round differently: a farm of mixed machines would then disagree on a pixel.
#pragma once

#include <cmath>

namespace tessera::detail {

namespace portable {
// 1 / n! for the exponential series, evaluated by the compiler (exactly as at run time).
constexpr double inverse_factorial(int n) {
    return n == 0 ? 1.0 : inverse_factorial(n - 1) / n;
}
}  // namespace portable

// e^x for |x| up to about 700; the Taylor series after reducing x by multiples of ln 2.
inline double portable_exp(double x) {
    constexpr double kLn2Hi = 6.93147180369123816490e-01;  // ln 2 split in two, so k * ln2_hi
    constexpr double kLn2Lo = 1.90821492927058770002e-10;  // is exact for |k| < 2^20
    constexpr double kInvLn2 = 1.44269504088896338700e+00;
    if (!(x > -745)) return x != x ? x : 0.0;  // NaN stays NaN; underflow to 0
    if (x > 709) return HUGE_VAL;
    const double k = std::nearbyint(x * kInvLn2);
    const double r = (x - k * kLn2Hi) - k * kLn2Lo;  // |r| <= 0.35
    double sum = portable::inverse_factorial(15);    // Horner: error below 1e-20 for |r| <= 0.35
    for (int n = 14; n >= 0; --n)
        sum = sum * r + portable::inverse_factorial(n);
    return std::ldexp(sum, static_cast<int>(k));
}

// Natural logarithm of x > 0: x = m 2^e with m in [sqrt(1/2), sqrt(2)), then the series of
// atanh for f = (m - 1) / (m + 1), |f| <= 0.172.
inline double portable_log(double x) {
    if (!(x > 0)) return x == 0 ? -HUGE_VAL : NAN;
    if (x == HUGE_VAL) return x;
    int e;
    double m = std::frexp(x, &e);  // m in [0.5, 1)
    if (m < 0.70710678118654752440) {
        m *= 2;
        --e;
    }
    const double f = (m - 1) / (m + 1), f2 = f * f;
    // atanh(f) = f (1 + f^2/3 + f^4/5 + ...), Horner in f^2 up to f^22/23.
    constexpr double kInverseOdd[] = {1.0 / 1,  1.0 / 3,  1.0 / 5,  1.0 / 7,  1.0 / 9,  1.0 / 11,
                                      1.0 / 13, 1.0 / 15, 1.0 / 17, 1.0 / 19, 1.0 / 21, 1.0 / 23};
    double sum = kInverseOdd[11];
    for (int n = 10; n >= 0; --n)
        sum = sum * f2 + kInverseOdd[n];
    constexpr double kLn2 = 6.93147180559945309417e-01;
    return 2 * f * sum + e * kLn2;
}

// x^y for x >= 0 (the Phong highlight's (R.V)^shininess).
inline double portable_pow(double x, double y) {
    if (x == 1 || y == 0) return 1;
    if (x == 0) return y > 0 ? 0.0 : HUGE_VAL;
    return portable_exp(y * portable_log(x));
}

// Sine and cosine of an angle in degrees. The reduction to [-45, 45] degrees is exact (fmod and
// multiples of 90 are exact), so multiples of 90 degrees give exactly 0 and +-1.
inline void portable_sincos_degrees(double degrees, double& s, double& c) {
    double a = std::fmod(degrees, 360.0);  // exact
    if (a < 0) a += 360;                   // exact: both below 2^53 in magnitude, same binade
    const double quadrant = std::nearbyint(a / 90);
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
