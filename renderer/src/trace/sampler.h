// Sample placement: n points in the unit square for pixel and area-light sampling, by the
// scene's sampler kind. A pattern is named by a 64-bit key (from seed, pixel, sample index and
// dimension), so the same key always gives the same points.
#pragma once

#include <cstdint>

#include "tessera/scene.h"

namespace tessera::detail {

struct Point2 {
    double x = 0, y = 0;  // in [0, 1)
};

// Point `index` (< count) of the `count`-point pattern `pattern`:
// - random: independent uniform points;
// - stratified: correlated multi-jittered (Kensler 2013): one point per cell of an m x n grid
//   with m * n = count exactly (stratified_grid), and one per row and column of the fine
//   (m n) x (m n) grid too; point `index` lies in cell (index % m, index / m);
// - sobol: the first two Sobol' dimensions, Owen-scrambled by hashing (Burley 2020), with a
//   scrambled index so every pattern is a different net of the sequence.
Point2 sample_2d(SamplerKind kind, std::uint64_t pattern, std::uint32_t index, std::uint32_t count);

// All `count` points of a pattern at once (the same points as sample_2d gives one by one).
void sample_pattern(SamplerKind kind, std::uint64_t pattern, std::uint32_t count, Point2* out);

// Points first .. first + n - 1 of a `count`-point pattern (first + n <= count), the same
// points as sample_2d gives. For sobol, `count` does not matter: its points form one
// progressive sequence.
void sample_range(SamplerKind kind, std::uint64_t pattern, std::uint32_t first, std::uint32_t n,
                  std::uint32_t count, Point2* out);

// The grid of a stratified pattern of `count` points: m columns and n rows, m * n = count,
// n the largest divisor of count not above its square root (a prime count gives a single row,
// stratified in x and, through the fine grid, in y: a Latin hypercube). A grid with empty
// cells would leave part of the square unsampled, and the estimate biased.
void stratified_grid(std::uint32_t count, std::uint32_t& m, std::uint32_t& n);

// Exposed for tests: a bijection of [0, n), chosen by `key`.
std::uint32_t permute(std::uint32_t i, std::uint32_t n, std::uint64_t key);
// Exposed for tests: nested uniform (Owen) scrambling of a 32-bit binary fraction.
std::uint32_t owen_scramble(std::uint32_t x, std::uint64_t key);
// Exposed for tests: the i-th point of the Sobol' sequence, dimensions 0 and 1, as fixed point.
std::uint32_t sobol_dim0(std::uint32_t i);
std::uint32_t sobol_dim1(std::uint32_t i);

}  // namespace tessera::detail
