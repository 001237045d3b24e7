// Tiles cover a region exactly once, and the pool runs each exactly once.
#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "tessera/tiles.h"
#include "trace/tile_pool.h"

namespace tessera::detail {
namespace {

TEST(Tiles, CoverTheRegionExactlyOnce) {
    for (int size : {1, 7, 16, 64, 1000}) {
        const Region region{3, 5, 100, 37};
        std::vector<int> covered(100 * 37, 0);
        for (const Region& t : tessera::plan_tiles(region, size)) {
            EXPECT_LE(t.width, size);
            EXPECT_LE(t.height, size);
            for (int y = t.y; y < t.y + t.height; ++y)
                for (int x = t.x; x < t.x + t.width; ++x)
                    ++covered[(y - 5) * 100 + (x - 3)];
        }
        for (int c : covered)
            ASSERT_EQ(c, 1) << "tile size " << size;
    }
}

TEST(Tiles, EdgeTilesAreClipped) {
    const auto tiles = tessera::plan_tiles({0, 0, 10, 10}, 4);
    ASSERT_EQ(tiles.size(), 9u);
    EXPECT_EQ(tiles[2], (Region{8, 0, 2, 4}));
    EXPECT_EQ(tiles[8], (Region{8, 8, 2, 2}));
}

TEST(Tiles, PoolRunsEveryTileOnce) {
    for (int threads : {1, 2, 4}) {
        std::vector<std::atomic<int>> runs(500);
        std::vector<std::atomic<int>> per_worker(threads);
        run_tiles(runs.size(), threads, [&](std::size_t tile, int worker) {
            ++runs[tile];
            ++per_worker[worker];
            return true;
        });
        int total = 0;
        for (auto& r : runs)
            EXPECT_EQ(r.load(), 1);
        for (auto& w : per_worker)
            total += w.load();
        EXPECT_EQ(total, 500);
    }
}

TEST(Tiles, PoolStopsHandingOutTilesAfterAStop) {
    std::atomic<int> started{0};
    run_tiles(1000, 2, [&](std::size_t tile, int) {
        ++started;
        return tile < 10;
    });
    // Tile 10 says stop; at most the other worker's tile in progress is started after it.
    EXPECT_LE(started.load(), 13);
    EXPECT_GE(started.load(), 11);
}

}  // namespace
}  // namespace tessera::detail

namespace tessera {
namespace {

TEST(Tiles, RegionFitsInsideTheImage) {
    EXPECT_TRUE((Region{0, 0, 640, 480}.fits_inside(640, 480)));
    EXPECT_TRUE((Region{639, 479, 1, 1}.fits_inside(640, 480)));
    EXPECT_FALSE((Region{639, 479, 2, 1}.fits_inside(640, 480)));
    EXPECT_FALSE((Region{-1, 0, 1, 1}.fits_inside(640, 480)));
    EXPECT_FALSE((Region{0, 0, 0, 1}.fits_inside(640, 480)));
    EXPECT_FALSE((Region{2147483647, 0, 2147483647, 1}.fits_inside(640, 480)));  // no overflow
}

}  // namespace
}  // namespace tessera
