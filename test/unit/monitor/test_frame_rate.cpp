// The update-loop rate meter: 30 ticks a second read 30; a 0.3 s stall shows in the minimum;
// a stall longer than the window reads 1 / gap; nothing before a full window.
#include <gtest/gtest.h>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/monitor/frame_rate.hpp"

using namespace erfinv_stage;

TEST(FrameRateMeter, SteadyRateAndStalls) {
  FrameRateMeter m(1.0);
  double t = 0;
  for (int i = 0; i < 20; ++i, t += 1.0 / 30) m.tick(t);
  EXPECT_TRUE(std::isnan(m.rate())) << "less than a window";
  EXPECT_TRUE(std::isnan(m.min_rate()));
  for (int i = 0; i < 60; ++i, t += 1.0 / 30) m.tick(t);
  EXPECT_NEAR(m.rate(), 30, 1);
  EXPECT_NEAR(m.min_rate(), 30, 1);
  // A 0.3 s stall: the window that holds it has ~0.7 s of ticks.
  t += 0.3;
  for (int i = 0; i < 60; ++i, t += 1.0 / 30) m.tick(t);
  EXPECT_NEAR(m.min_rate(), 22, 1.5);
  EXPECT_NEAR(m.rate(), 30, 1);
  EXPECT_NEAR(m.mean_rate(), 139.0 / (t - 1.0 / 30), 0.5);
  // A 2.5 s stall: 0.4 fps.
  t += 2.5;
  m.tick(t);
  EXPECT_NEAR(m.min_rate(), 1 / (2.5 + 1.0 / 30), 1e-6);
  m.reset();
  EXPECT_TRUE(std::isnan(m.min_rate()));
  EXPECT_TRUE(std::isnan(m.mean_rate()));
}

TEST(FrameRateMeter, WindowMustBePositive) { EXPECT_THROW(FrameRateMeter(0.0), InvalidArgument); }
