// Rounding-error bounds for double arithmetic (Higham's gamma_n), used where a result must be
// known to lie on one side of a surface despite rounding.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace tessera::detail {

// Unit roundoff of double: half the machine epsilon.
inline constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon() * 0.5;

// Bound on the relative error of n successive roundings: |prod(1 + d_i) - 1| <= gamma(n).
constexpr double gamma(int n) {
    return (n * kUnitRoundoff) / (1 - n * kUnitRoundoff);
}

// The next double above / below a finite x, by stepping its bit pattern (inline: the
// library's nextafter is a call, and this runs for every ray that leaves a surface).
inline double next_up(double x) {
    if (x == 0) return std::numeric_limits<double>::denorm_min();  // from +0 and -0 alike
    const auto bits = std::bit_cast<std::uint64_t>(x);
    return std::bit_cast<double>(x > 0 ? bits + 1 : bits - 1);
}
inline double next_down(double x) {
    return -next_up(-x);
}

// Single precision: unit roundoff and gamma_n.
inline constexpr float kFloatRoundoff = 0.5f * std::numeric_limits<float>::epsilon();
constexpr float gamma_f(int n) {
    return (n * kFloatRoundoff) / (1 - n * kFloatRoundoff);
}

// The next float above / below a finite x (no library call).
inline float next_up(float x) {
    if (x == 0) return std::numeric_limits<float>::denorm_min();
    const auto bits = std::bit_cast<std::uint32_t>(x);
    return std::bit_cast<float>(x > 0 ? bits + 1 : bits - 1);
}
inline float next_down(float x) {
    return -next_up(-x);
}

// A double rounded to float downward / upward (toward -inf / +inf); infinities stay.
inline float float_down(double x) {
    const auto f = static_cast<float>(x);
    return static_cast<double>(f) > x ? next_down(f) : f;
}
inline float float_up(double x) {
    const auto f = static_cast<float>(x);
    return static_cast<double>(f) < x ? next_up(f) : f;
}

}  // namespace tessera::detail
