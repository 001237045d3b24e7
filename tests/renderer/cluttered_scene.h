// A test scene for the shadow-ray culls (bundle_cull.h, light_buffer.h): a few dozen objects
// of every bounded kind, opaque and transparent, scattered above a floor.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <random>

#include "tessera/scene.h"

namespace tessera::detail {

// A few dozen objects of every bounded kind, opaque and transparent, scattered between a
// floor and a rectangular light, some of them thin and small so that rays graze them.
Scene cluttered_scene(std::mt19937_64& rng);

// What a cull test compared: shadow factors of each kind (so that the comparison is not
// vacuous), and how many items the cull kept of those it was offered.
struct CullTally {
    std::size_t kept = 0, offered = 0, blocked = 0, tinted = 0, clear = 0;

    void add(const Color& factor) {
        if (factor == Color{0, 0, 0}) {
            ++blocked;
        } else if (factor == Color{1, 1, 1}) {
            ++clear;
        } else {
            ++tinted;
        }
    }
    // Rays of all three kinds compared, and most items dropped.
    void expect_covered(std::size_t each_kind) const {
        EXPECT_GT(blocked, each_kind);
        EXPECT_GT(tinted, each_kind);
        EXPECT_GT(clear, each_kind);
        EXPECT_LT(kept * 2, offered);
    }
};

}  // namespace tessera::detail
