// PairByKey: halves meet by key in either order; unmatched halves are bounded, oldest out first.
#include "erfinv_stage/ros/pair_by_key.hpp"

#include <gtest/gtest.h>

#include <string>

namespace erfinv_stage {
namespace {

TEST(PairByKey, HalvesMeetInEitherOrder) {
  PairByKey<int, std::string> p;
  EXPECT_FALSE(p.add_first("a", 1));
  EXPECT_FALSE(p.add_second("b", "B"));
  const auto ab = p.add_second("a", "A");
  ASSERT_TRUE(ab);
  EXPECT_EQ(ab->first, 1);
  EXPECT_EQ(ab->second, "A");
  const auto bb = p.add_first("b", 2);
  ASSERT_TRUE(bb);
  EXPECT_EQ(bb->first, 2);
  EXPECT_EQ(bb->second, "B");
  EXPECT_EQ(p.waiting_first(), 0u);
  EXPECT_EQ(p.waiting_second(), 0u);
}

TEST(PairByKey, UnmatchedHalvesAreBoundedOldestFirst) {
  PairByKey<int, int> p(3);
  // Keys whose order by name is not their order of arrival.
  for (const char* k : {"plan-9", "plan-10", "plan-11", "plan-12"}) p.add_first(k, 0);
  EXPECT_EQ(p.waiting_first(), 3u);
  EXPECT_FALSE(p.add_second("plan-9", 1)) << "the oldest should have gone";
  EXPECT_TRUE(p.add_second("plan-10", 1));
  EXPECT_TRUE(p.add_second("plan-12", 1));
}

TEST(PairByKey, ARepeatedKeyReplacesTheWaitingHalf) {
  PairByKey<int, int> p;
  p.add_first("a", 1);
  p.add_first("a", 2);
  EXPECT_EQ(p.waiting_first(), 1u);
  const auto pair = p.add_second("a", 0);
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->first, 2);
}

}  // namespace
}  // namespace erfinv_stage
