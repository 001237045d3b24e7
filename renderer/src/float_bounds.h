// Rounding-error bounds for double arithmetic (Higham's gamma_n), used where a result must be
// known to lie on one side of a surface despite rounding.
#pragma once

#include <cmath>
#include <limits>

namespace tessera::detail {

// Unit roundoff of double: half the machine epsilon.
inline constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon() * 0.5;

// Bound on the relative error of n successive roundings: |prod(1 + d_i) - 1| <= gamma(n).
constexpr double gamma(int n) {
    return (n * kUnitRoundoff) / (1 - n * kUnitRoundoff);
}

inline double next_up(double x) {
    return std::nextafter(x, std::numeric_limits<double>::infinity());
}
inline double next_down(double x) {
    return std::nextafter(x, -std::numeric_limits<double>::infinity());
}

}  // namespace tessera::detail
