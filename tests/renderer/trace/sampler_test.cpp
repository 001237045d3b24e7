// Sample patterns: in the unit square, deterministic, and stratified as each kind promises.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "trace/sampler.h"

namespace tessera::detail {
namespace {

std::vector<Point2> pattern(SamplerKind kind, std::uint64_t key, std::uint32_t n) {
    std::vector<Point2> p;
    for (std::uint32_t i = 0; i < n; ++i)
        p.push_back(sample_2d(kind, key, i, n));
    return p;
}

// Whether every cell of a cols x rows grid over the square holds exactly one point.
bool one_per_cell(const std::vector<Point2>& pts, int cols, int rows) {
    std::vector<int> count(cols * rows, 0);
    for (const auto& p : pts)
        ++count[static_cast<int>(p.y * rows) * cols + static_cast<int>(p.x * cols)];
    for (int c : count) {
        if (c != 1) return false;
    }
    return true;
}

TEST(Sampler, AllKindsStayInTheUnitSquare) {
    for (auto kind : {SamplerKind::random, SamplerKind::stratified, SamplerKind::sobol}) {
        for (std::uint32_t n : {1u, 2u, 3u, 7u, 16u, 64u, 100u}) {
            for (std::uint64_t key = 0; key < 50; ++key) {
                for (const auto& p : pattern(kind, key, n)) {
                    ASSERT_TRUE(p.x >= 0 && p.x < 1 && p.y >= 0 && p.y < 1);
                }
            }
        }
    }
}

TEST(Sampler, SameKeySamePointsOtherKeyOtherPoints) {
    for (auto kind : {SamplerKind::random, SamplerKind::stratified, SamplerKind::sobol}) {
        const auto a = pattern(kind, 77, 16), b = pattern(kind, 77, 16), c = pattern(kind, 78, 16);
        for (int i = 0; i < 16; ++i) {
            EXPECT_EQ(a[i].x, b[i].x);
            EXPECT_EQ(a[i].y, b[i].y);
        }
        EXPECT_NE(a[0].x, c[0].x);
    }
}

TEST(Sampler, WholePatternsEqualTheirPointsOneByOne) {
    for (auto kind : {SamplerKind::random, SamplerKind::stratified, SamplerKind::sobol}) {
        for (std::uint32_t n : {1u, 5u, 16u, 64u, 300u, 5000u}) {
            std::vector<Point2> batch(n);
            sample_pattern(kind, 4321, n, batch.data());
            const auto single = pattern(kind, 4321, n);
            for (std::uint32_t i = 0; i < n; ++i) {
                ASSERT_EQ(batch[i].x, single[i].x) << n << " " << i;
                ASSERT_EQ(batch[i].y, single[i].y) << n << " " << i;
            }
        }
    }
}

TEST(Sampler, StratifiedFillsEveryCellAndEveryRowAndColumn) {
    for (std::uint64_t key = 0; key < 20; ++key) {
        const auto p = pattern(SamplerKind::stratified, key, 16);
        EXPECT_TRUE(one_per_cell(p, 4, 4));
        EXPECT_TRUE(one_per_cell(p, 16, 1));  // one point per column of the fine grid
        EXPECT_TRUE(one_per_cell(p, 1, 16));  // and per row
        const auto q = pattern(SamplerKind::stratified, key, 12);  // 4 x 3 grid
        EXPECT_TRUE(one_per_cell(q, 4, 3));
        EXPECT_TRUE(one_per_cell(q, 12, 1));
    }
}

TEST(Sampler, SobolPrefixesAreNets) {
    // The first 2^k points of every scrambled pattern: one point in each elementary interval
    // of area 2^-k, of every shape (a (0, k, 2)-net).
    for (std::uint64_t key = 0; key < 20; ++key) {
        for (int k : {2, 4, 6}) {
            const std::uint32_t n = 1u << k;
            const auto p = pattern(SamplerKind::sobol, key, n);
            for (int j = 0; j <= k; ++j) {
                EXPECT_TRUE(one_per_cell(p, 1 << j, 1 << (k - j))) << key << " " << k << " " << j;
            }
        }
    }
}

TEST(Sampler, PermuteIsABijection) {
    for (std::uint32_t n : {1u, 2u, 3u, 5u, 16u, 17u, 1000u}) {
        for (std::uint64_t key = 0; key < 10; ++key) {
            std::set<std::uint32_t> seen;
            for (std::uint32_t i = 0; i < n; ++i) {
                const std::uint32_t p = permute(i, n, key);
                EXPECT_LT(p, n);
                seen.insert(p);
            }
            EXPECT_EQ(seen.size(), n);
        }
    }
}

TEST(Sampler, OwenScrambleKeepsPrefixBlocks) {
    // Scrambling maps each aligned block of 2^j fractions (same top bits) onto another block.
    for (std::uint64_t key = 0; key < 10; ++key) {
        std::set<std::uint32_t> tops;
        for (std::uint32_t i = 0; i < 16; ++i)
            tops.insert(owen_scramble(i << 28, key) >> 28);
        EXPECT_EQ(tops.size(), 16u);
    }
    EXPECT_EQ(sobol_dim1(0), 0u);
    EXPECT_EQ(sobol_dim1(1), 1u << 31);
    EXPECT_EQ(sobol_dim1(2), 3u << 30);
    EXPECT_EQ(sobol_dim1(3), 1u << 30);
}

TEST(Sampler, RandomPointsAreUniform) {
    // A chi-square test over 10 x 10 cells, 10000 points: mean 100 per cell.
    std::vector<int> count(100, 0);
    for (std::uint32_t i = 0; i < 10000; ++i) {
        const Point2 p = sample_2d(SamplerKind::random, 99, i, 10000);
        ++count[static_cast<int>(p.y * 10) * 10 + static_cast<int>(p.x * 10)];
    }
    double chi2 = 0;
    for (int c : count)
        chi2 += (c - 100.0) * (c - 100.0) / 100.0;
    EXPECT_LT(chi2, 148);  // the 99.9th percentile of chi-square with 99 degrees of freedom
}

}  // namespace
}  // namespace tessera::detail
