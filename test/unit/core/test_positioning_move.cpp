#include <gtest/gtest.h>

#include <cmath>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/positioning_move.hpp"

using namespace erfinv_stage;

namespace {

void expect_rest_to_rest(const Trajectory& m, double from, double to, double v, double a) {
  EXPECT_NEAR(m.state(m.t_begin()).x, from, 1e-12);
  EXPECT_NEAR(m.state(m.t_end()).x, to, 1e-9);
  EXPECT_NEAR(m.state(m.t_begin()).v, 0.0, 1e-12);
  EXPECT_NEAR(m.state(m.t_end()).v, 0.0, 1e-9);
  double prev = from;
  for (const auto& s : m.sample(1e-4)) {
    EXPECT_LE(std::fabs(s.v), v * (1 + 1e-12));
    EXPECT_LE(std::fabs(s.a), a * (1 + 1e-12));
    // monotone towards the target
    EXPECT_GE((s.x - prev) * (to - from), -1e-12);
    prev = s.x;
  }
}

}  // namespace

TEST(PositioningMove, TrapezoidBothDirections) {
  const auto fwd = plan_positioning_move(10, 70, 50, 1000, 0, 0, 120);
  expect_rest_to_rest(fwd, 10, 70, 50, 1000);
  // 2 ramps of 0.05 s (1.25 mm each) + 57.5 mm at 50 mm/s
  EXPECT_NEAR(fwd.t_end(), 0.1 + 57.5 / 50.0, 1e-12);
  const auto back = plan_positioning_move(70, 10, 50, 1000, 2.0, 0, 120);
  expect_rest_to_rest(back, 70, 10, 50, 1000);
  EXPECT_NEAR(back.t_begin(), 2.0, 1e-15);
}

TEST(PositioningMove, ShortMoveIsTriangular) {
  const auto m = plan_positioning_move(0, 1, 50, 1000, 0, 0, 120);
  expect_rest_to_rest(m, 0, 1, 50, 1000);
  EXPECT_NEAR(m.t_end(), 2.0 * std::sqrt(1.0 / 1000.0), 1e-12);
}

TEST(PositioningMove, ZeroLengthIsARest) {
  const auto m = plan_positioning_move(5, 5, 50, 1000, 1, 0, 120);
  EXPECT_DOUBLE_EQ(m.t_end(), 1.0);
  EXPECT_DOUBLE_EQ(m.state(1.0).x, 5.0);
}

TEST(PositioningMove, BadInputNamesTheBound) {
  EXPECT_THROW(plan_positioning_move(0, 130, 50, 1000, 0, 0, 120), InvalidArgument);
  EXPECT_THROW(plan_positioning_move(0, 10, 0, 1000, 0, 0, 120), InvalidArgument);
  EXPECT_THROW(plan_positioning_move(0, 10, 50, NAN, 0, 0, 120), InvalidArgument);
  try {
    plan_positioning_move(0, 130, 50, 1000, 0, 0, 120);
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("130"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("120"), std::string::npos);
  }
}
