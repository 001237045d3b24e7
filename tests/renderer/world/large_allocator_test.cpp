// The allocator of the World's large arrays: small blocks from operator new, large ones mapped
// on their own at huge-page boundaries; contents survive growth either way.
#include "world/large_allocator.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>

namespace tessera::detail {
namespace {

TEST(LargeAllocator, LargeBlocksAreMappedAtHugePageBoundaries) {
    LargeVector<std::uint64_t> v(LargeAllocator<std::uint64_t>::kMappedBytes / 8);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % kHugePage, 0u);
    std::iota(v.begin(), v.end(), std::uint64_t{0});
    const std::size_t filled = v.size();
    v.resize(3 * filled + 5, 7);  // moved to a larger mapping
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % kHugePage, 0u);
    for (std::size_t i = 0; i < filled; ++i)
        ASSERT_EQ(v[i], i);
    EXPECT_EQ(v.back(), 7u);
}

TEST(LargeAllocator, SmallBlocksGrowIntoLargeOnesAndBack) {
    LargeVector<std::uint32_t> v;
    for (std::uint32_t i = 0; i < (3u << 20); ++i)  // 12 MiB, through every capacity on the way
        v.push_back(i * 3);
    for (std::uint32_t i = 0; i < v.size(); ++i)
        ASSERT_EQ(v[i], i * 3);
    v.resize(10);
    v.shrink_to_fit();  // back to operator new
    EXPECT_EQ(v[9], 27u);
    LargeVector<std::uint32_t> copy = v;
    EXPECT_EQ(copy, v);
}

}  // namespace
}  // namespace tessera::detail
