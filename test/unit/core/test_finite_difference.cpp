#include <gtest/gtest.h>

#include <cmath>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/finite_difference.hpp"

using namespace erfinv_stage;

// A parabola: the central secant is exact inside (even on uneven spacing it is the slope at the
// interval's midpoint); the ends are the one-sided secants, not 0.
TEST(FiniteDifference, CentralInsideOneSidedAtTheEnds) {
  const std::vector<double> t = {0.0, 1.0, 2.0, 4.0, 5.0};
  std::vector<double> y;
  for (double ti : t) y.push_back(ti * ti);
  const std::vector<double> d = finite_difference(t, y);
  ASSERT_EQ(d.size(), t.size());
  EXPECT_DOUBLE_EQ(d[0], 1.0);                      // (1 - 0) / 1
  EXPECT_DOUBLE_EQ(d[1], (4.0 - 0.0) / 2.0);        // 2 t at t = 1
  EXPECT_DOUBLE_EQ(d[2], (16.0 - 1.0) / 3.0);       // uneven: slope at t = 2.5
  EXPECT_DOUBLE_EQ(d[3], (25.0 - 4.0) / 3.0);
  EXPECT_DOUBLE_EQ(d[4], (25.0 - 16.0) / 1.0);      // one-sided end
}

TEST(FiniteDifference, ConstantSpeedIsExactEverywhereIncludingTheEnds) {
  std::vector<double> t, x;
  for (int i = 0; i < 50; ++i) {
    t.push_back(0.001 * i);
    x.push_back(3.0 + 40.0 * t.back());
  }
  for (double v : finite_difference(t, x)) EXPECT_NEAR(v, 40.0, 1e-9);
}

TEST(FiniteDifference, SmallAndBadInput) {
  EXPECT_TRUE(finite_difference({}, {}).empty());
  EXPECT_EQ(finite_difference({1.0}, {5.0}), std::vector<double>{0.0});
  EXPECT_THROW(finite_difference({0.0, 1.0}, {1.0}), InvalidArgument);
  try {
    finite_difference({0.0, 1.0, 1.0}, {0.0, 1.0, 2.0});
    FAIL() << "equal times must be refused";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("t[2] = 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(finite_difference({0.0, NAN}, {0.0, 1.0}), InvalidArgument);
}
