#include "trace/sampler.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "trace/hash.h"

namespace tessera::detail {
namespace {

constexpr double kTwoToMinus32 = 1.0 / 4294967296.0;

// Rounding can carry a sum of fractions up to 1.0; the unit square is half-open.
Point2 in_unit_square(double x, double y) {
    constexpr double kBelowOne = 0x1.fffffffffffffp-1;
    return {std::min(x, kBelowOne), std::min(y, kBelowOne)};
}

// A bijection of [0, 2^k) for the mask w = 2^k - 1: each step keeps the low k bits a function
// of the low k bits alone, and is invertible on them (xor, odd multiply, masked xorshift).
std::uint32_t mix_masked(std::uint32_t i, std::uint32_t w, std::uint64_t key) {
    const auto k0 = static_cast<std::uint32_t>(key);
    const auto k1 = static_cast<std::uint32_t>(key >> 32);
    i ^= k0;
    i *= 0x9e3779b1u;
    i ^= (i & w) >> 3;
    i += k1;
    i *= 0x85ebca77u | 1u;
    i ^= (i & w) >> 7;
    i ^= k1 >> 5;
    i *= (k0 >> 1) | 1u;
    i ^= (i & w) >> 2;
    i *= 0xc2b2ae3du;
    i ^= (i & w) >> 11;
    return i & w;
}

// Bits in the opposite order; the byte swap is one instruction.
std::uint32_t reverse_bits(std::uint32_t x) {
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    return __builtin_bswap32(x);  // GCC and Clang; std::byteswap is C++23
}

// The second Sobol' dimension (primitive polynomial x + 1: direction numbers v_1 = 1/2,
// v_k = v_{k-1} xor v_{k-1} / 2) as four tables of 256: the xor of the direction numbers
// selected by each byte of the index. `Reversed` keeps the direction numbers bit-reversed,
// which is the form the Owen scramble works on.
template <bool Reversed>
struct SobolDim1Tables {
    std::uint32_t t[4][256];
    constexpr SobolDim1Tables() : t{} {
        std::uint32_t v[32] = {};
        v[0] = 1u << 31;
        for (int k = 1; k < 32; ++k)
            v[k] = v[k - 1] ^ (v[k - 1] >> 1);
        if (Reversed) {
            for (std::uint32_t& d : v) {
                std::uint32_t r = 0;
                for (int j = 0; j < 32; ++j)
                    r |= ((d >> j) & 1u) << (31 - j);
                d = r;
            }
        }
        for (int b = 0; b < 4; ++b) {
            for (std::uint32_t byte = 0; byte < 256; ++byte) {
                std::uint32_t x = 0;
                for (int j = 0; j < 8; ++j) {
                    if (byte & (1u << j)) x ^= v[8 * b + j];
                }
                t[b][byte] = x;
            }
        }
    }
    // Point i of the dimension.
    constexpr std::uint32_t operator()(std::uint32_t i) const {
        return t[0][i & 0xffu] ^ t[1][(i >> 8) & 0xffu] ^ t[2][(i >> 16) & 0xffu] ^ t[3][i >> 24];
    }
};
constexpr SobolDim1Tables<false> kSobolDim1;
constexpr SobolDim1Tables<true> kSobolDim1Reversed;

// A permutation of 32-bit words in which every output bit depends only on the input bits at
// or below it (Laine and Karras 2011): on bit-reversed fractions it is an Owen scramble.
std::uint32_t laine_karras(std::uint32_t x, std::uint64_t key) {
    const auto k0 = static_cast<std::uint32_t>(key);
    const auto k1 = static_cast<std::uint32_t>(key >> 32);
    x += k0;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x *= k1 | 1u;
    x ^= x * 0x8d22f6e6u;
    x += k1 >> 3;
    x ^= x * 0x3d20adeau;
    return x;
}

// What a pattern's points share: derived from its key once, not once per point.
struct PatternKeys {
    std::uint64_t k[5];
    std::uint32_t m = 1, n = 1;  // stratified: the m x n grid

    PatternKeys(SamplerKind kind, std::uint64_t pattern, std::uint32_t count) {
        for (int i = 0; i < 5; ++i)
            k[i] = hash(pattern, i);
        if (kind == SamplerKind::stratified) stratified_grid(count, m, n);
    }
};

Point2 sample_random(const PatternKeys& keys, std::uint32_t index) {
    return {to_unit(stream(keys.k[0], index)), to_unit(stream(keys.k[1], index))};
}

// Point `index` of the m x n grid (cell `column`, `row`: index % m, index / m, known to the
// caller), given the permuted column and row of its fine position: the point lies in that
// cell and, inside it, at fine row sy of n and column sx of m, so that the points are also
// stratified in each axis alone. In units of the fine grid (m n to a side) the corner is an
// exact integer: one division per axis, and both jitters from one hash (32 bits each, far
// finer than any fine cell; corner plus jitter is exact for patterns of up to 2^21 points).
Point2 cmj_point(const PatternKeys& keys, std::uint32_t index, std::uint32_t column,
                 std::uint32_t row, std::uint32_t sx, std::uint32_t sy) {
    const std::uint64_t jitter = stream(keys.k[3], index);
    const double jx = static_cast<double>(jitter >> 32) * kTwoToMinus32;
    const double jy = static_cast<double>(jitter & 0xffffffffu) * kTwoToMinus32;
    const double fine = static_cast<double>(keys.m) * keys.n;
    const double x = static_cast<double>(std::uint64_t{column} * keys.n + sy);
    const double y = static_cast<double>(std::uint64_t{row} * keys.m + sx);
    return in_unit_square((x + jx) / fine, (y + jy) / fine);
}

Point2 sample_cmj(const PatternKeys& keys, std::uint32_t index) {
    const std::uint32_t column = index % keys.m, row = index / keys.m;
    return cmj_point(keys, index, column, row, permute(column, keys.m, keys.k[1]),
                     permute(row, keys.n, keys.k[2]));
}

Point2 sample_sobol(const PatternKeys& keys, std::uint32_t index) {
    // owen_scramble(sobol_dim0(i)) and owen_scramble(sobol_dim1(i)) with the bit reversals
    // that cancel left out: dimension 0 is the reversed index, and dimension 1 has a table of
    // reversed direction numbers (the same points, half the work).
    const std::uint32_t i = owen_scramble(index, keys.k[1]);
    const std::uint32_t x = reverse_bits(laine_karras(i, keys.k[2]));
    const std::uint32_t y = reverse_bits(laine_karras(kSobolDim1Reversed(i), keys.k[3]));
    // 32 bits of the fraction, then a jitter inside the last 2^-32 cell (32 bits of one hash
    // for each axis), so that the points fill the square rather than a fixed-point lattice.
    const std::uint64_t jitter = stream(keys.k[4], index);
    const double dx = static_cast<double>(jitter >> 32) * kTwoToMinus32 * kTwoToMinus32;
    const double dy = static_cast<double>(jitter & 0xffffffffu) * kTwoToMinus32 * kTwoToMinus32;
    return in_unit_square(x * kTwoToMinus32 + dx, y * kTwoToMinus32 + dy);
}

Point2 sample(SamplerKind kind, const PatternKeys& keys, std::uint32_t index) {
    switch (kind) {
        case SamplerKind::random:
            return sample_random(keys, index);
        case SamplerKind::stratified:
            return sample_cmj(keys, index);
        case SamplerKind::sobol:
            return sample_sobol(keys, index);
    }
    return sample_random(keys, index);
}

}  // namespace

std::uint32_t permute(std::uint32_t i, std::uint32_t n, std::uint64_t key) {
    if (n <= 1) return 0;
    const std::uint32_t w = std::bit_ceil(n) - 1;
    // Cycle-walking: a bijection of [0, 2^k) restricted to [0, n) by walking past the values
    // outside it; it ends because the cycle through i holds i itself.
    do {
        i = mix_masked(i, w, key);
    } while (i >= n);
    return i;
}

std::uint32_t owen_scramble(std::uint32_t x, std::uint64_t key) {
    return reverse_bits(laine_karras(reverse_bits(x), key));
}

std::uint32_t sobol_dim0(std::uint32_t i) {
    return reverse_bits(i);
}

std::uint32_t sobol_dim1(std::uint32_t i) {
    return kSobolDim1(i);
}

void stratified_grid(std::uint32_t count, std::uint32_t& m, std::uint32_t& n) {
    // The divisor of count nearest its square root from below, searched once per count (the
    // patterns of one render mostly share a count).
    thread_local std::uint32_t last_count = 0, last_n = 1;
    if (count != last_count) {
        std::uint32_t d = static_cast<std::uint32_t>(std::sqrt(static_cast<double>(count)));
        while (d > 1 && (static_cast<std::uint64_t>(d) * d > count || count % d != 0))
            --d;
        last_count = count;
        last_n = std::max(d, 1u);
    }
    n = last_n;
    m = count == 0 ? 1 : count / n;
}

Point2 sample_2d(SamplerKind kind, std::uint64_t pattern, std::uint32_t index,
                 std::uint32_t count) {
    return sample(kind, PatternKeys(kind, pattern, count), index);
}

void sample_range(SamplerKind kind, std::uint64_t pattern, std::uint32_t first, std::uint32_t n,
                  std::uint32_t count, Point2* out) {
    const PatternKeys keys(kind, pattern, count);
    // A grid pattern's points share the permutations of their columns and rows: computed
    // once per range rather than once per point where the range spans whole rows (a light's
    // share of its pattern), each as sample_cmj computes it.
    if (kind != SamplerKind::stratified || keys.m > 64 || n < keys.m) {
        for (std::uint32_t i = 0; i < n; ++i)
            out[i] = sample(kind, keys, first + i);
        return;
    }
    std::uint32_t sx[64];
    for (std::uint32_t c = 0; c < keys.m; ++c)
        sx[c] = permute(c, keys.m, keys.k[1]);
    std::uint32_t row = first / keys.m, column = first % keys.m;
    std::uint32_t sy = permute(row, keys.n, keys.k[2]);
    for (std::uint32_t i = 0; i < n; ++i) {
        if (column == keys.m) {
            column = 0;
            sy = permute(++row, keys.n, keys.k[2]);
        }
        out[i] = cmj_point(keys, first + i, column, row, sx[column], sy);
        ++column;
    }
}

void sample_pattern(SamplerKind kind, std::uint64_t pattern, std::uint32_t count, Point2* out) {
    sample_range(kind, pattern, 0, count, count, out);
}

}  // namespace tessera::detail
