// The budget of bytes parsed at once: shares add up to at most the budget, a share waits for
// bytes given back, and one larger than the budget takes the whole budget.
#include "parse_budget.h"

#include <gtest/gtest.h>

#include <thread>

namespace tessera::server {
namespace {

using std::chrono::milliseconds;

TEST(ParseBudget, SharesAddUpToTheBudgetAndComeBack) {
    ParseBudget budget(100);
    {
        const auto a = budget.take(60, milliseconds(0));
        ASSERT_TRUE(a);
        const auto b = budget.take(40, milliseconds(0));
        ASSERT_TRUE(b);
        EXPECT_FALSE(budget.take(1, milliseconds(10)));
        EXPECT_EQ(budget.free_bytes(), 0u);
    }
    EXPECT_EQ(budget.free_bytes(), 100u);
    // Larger than the budget: the whole budget, once it is free.
    const auto all = budget.take(1000, milliseconds(0));
    ASSERT_TRUE(all);
    EXPECT_EQ(budget.free_bytes(), 0u);
}

TEST(ParseBudget, AShareWaitsForBytesGivenBack) {
    ParseBudget budget(10);
    auto first = std::make_unique<ParseBudget::Share>(budget.take(10, milliseconds(0)));
    ASSERT_TRUE(*first);
    std::thread giver([&] {
        std::this_thread::sleep_for(milliseconds(50));
        first.reset();
    });
    // Waits (generously: the bound only catches a hang) until the first share is given back.
    const auto second = budget.take(10, std::chrono::seconds(20));
    giver.join();
    EXPECT_TRUE(second);
}

TEST(ParseBudget, AShareGrowsAsABodyArrivesAndGivesAllBack) {
    ParseBudget budget(100);
    {
        auto reading = budget.empty_share();
        ASSERT_TRUE(reading);
        const auto soon = std::chrono::steady_clock::now() + milliseconds(10);
        EXPECT_TRUE(reading.grow_to(30, soon));
        EXPECT_TRUE(reading.grow_to(70, soon));
        EXPECT_TRUE(reading.grow_to(50, soon));  // never shrinks
        EXPECT_EQ(reading.bytes(), 70u);
        EXPECT_EQ(budget.free_bytes(), 30u);
        // Beyond what is free: refused by the deadline, the share as it was.
        auto other = budget.take(30, milliseconds(0));
        EXPECT_FALSE(reading.grow_to(80, std::chrono::steady_clock::now() + milliseconds(10)));
        EXPECT_EQ(reading.bytes(), 70u);
    }
    EXPECT_EQ(budget.free_bytes(), 100u);
}

}  // namespace
}  // namespace tessera::server
