// The tiling rule (client/src/tiling.cpp): enough tiles for the slots, none so small that a
// request's fixed cost weighs next to its tracing.
#include "tessera/client/tiling.h"

#include <gtest/gtest.h>

#include "tessera/region.h"
#include "tessera/tiles.h"

namespace tessera::client {
namespace {

std::size_t tiles_of(const SceneCost& c, int slots) {
    return plan_tiles(Region{0, 0, c.width, c.height}, auto_tile_size(c, slots)).size();
}

const SceneCost kWhitted{640, 480, 1, 3, 0};
const SceneCost kSoftShadows{640, 480, 4, 64, 0};
const SceneCost kHeavy{1920, 1080, 1, 1, 1'000'000};

TEST(Tiling, ATinyImageIsOneTile) {
    EXPECT_EQ(tiles_of({16, 16, 1, 1, 0}, 4), 1u);
    EXPECT_EQ(tiles_of({40, 30, 1, 1, 0}, 8), 1u);
}

TEST(Tiling, AnExpensiveSceneGetsSeveralWavesForTheSlots) {
    for (int slots : {2, 4, 8}) {
        const std::size_t n = tiles_of(kSoftShadows, slots);
        EXPECT_GE(n, static_cast<std::size_t>(4 * slots)) << slots;
        // At most the waves asked for, give or take the rounding of the side.
        EXPECT_LE(n, static_cast<std::size_t>(8 * slots * 2)) << slots;
    }
}

TEST(Tiling, ACheapPixelGetsFewerLargerTilesThanAnExpensiveOne) {
    EXPECT_GT(auto_tile_size(kWhitted, 4), auto_tile_size(kSoftShadows, 4));
    // More slots never mean fewer tiles.
    for (const SceneCost& c : {kWhitted, kSoftShadows, kHeavy}) {
        EXPECT_LE(tiles_of(c, 2), tiles_of(c, 4));
        EXPECT_LE(tiles_of(c, 4), tiles_of(c, 16));
    }
}

TEST(Tiling, EveryTileHasEnoughWorkForItsRequest) {
    // Whitted on 4 slots: still a tile a slot or more, but not the 80 of 64 px tiles.
    const std::size_t whitted = tiles_of(kWhitted, 4);
    EXPECT_GE(whitted, 4u);
    EXPECT_LT(whitted, 80u);
    // The heavy terrain: far fewer than the 510 tiles of 64 px.
    const std::size_t heavy = tiles_of(kHeavy, 4);
    EXPECT_GE(heavy, 4u);
    EXPECT_LE(heavy, 64u);
}

TEST(Tiling, OddInputsGiveASaneSide) {
    for (const SceneCost& c : {SceneCost{0, 0, 0, 0, 0}, SceneCost{1, 100000, 1, 1, 0},
                               SceneCost{100000, 100000, 1000, 1000, 1ull << 40}}) {
        for (int slots : {0, 1, 1000}) {
            const int side = auto_tile_size(c, slots);
            EXPECT_GE(side, 16);
            EXPECT_LE(side, 1024);
        }
    }
}

}  // namespace
}  // namespace tessera::client
