// executed - planned on the plan's samples: Hermite on (x, v) is exact for a cubic, so a known
// offset comes back exactly between coarse plan samples; samples outside the plan are skipped.
#include <gtest/gtest.h>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/monitor/trajectory_difference.hpp"

using namespace erfinv_stage;

namespace {

TrajectoryState cubic(double t) {  // x = t^3 - 2 t^2 + 3 t
  return {t, t * t * t - 2 * t * t + 3 * t, 3 * t * t - 4 * t + 3, 6 * t - 4};
}

}  // namespace

TEST(PositionDifference, ExactOnACubicBetweenCoarseSamples) {
  std::vector<TrajectoryState> plan, flown;
  for (int i = 0; i <= 4; ++i) plan.push_back(cubic(0.5 * i));  // 0 .. 2 s every 0.5 s
  for (int i = -3; i <= 230; ++i) {                                // -0.03 .. 2.3 s
    TrajectoryState s = cubic(0.01 * i);
    s.x += 0.002;  // 2 um ahead
    flown.push_back(s);
  }
  const Curve d = position_difference(flown, plan, 1e3);
  ASSERT_EQ(d.x.size(), 201u);  // 0 .. 2 s only
  EXPECT_DOUBLE_EQ(d.x.front(), 0.0);
  EXPECT_NEAR(d.x.back(), 2.0, 1e-12);
  for (std::size_t i = 0; i < d.y.size(); ++i) EXPECT_NEAR(d.y[i], 2.0, 1e-9) << d.x[i];
}

TEST(PositionDifference, EmptyInAndBadTimes) {
  EXPECT_TRUE(position_difference({}, {cubic(0), cubic(1)}, 1).empty());
  EXPECT_TRUE(position_difference({cubic(0)}, std::vector<TrajectoryState>{}, 1).empty());
  EXPECT_THROW(position_difference({cubic(0)}, {cubic(1), cubic(1)}, 1), InvalidArgument);
}
