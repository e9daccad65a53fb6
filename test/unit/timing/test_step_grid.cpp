// The one count <-> mm conversion and the one step tolerance, and the one plan <-> clock time.
#include <gtest/gtest.h>

#include "erfinv_stage/timing/carriage_position.hpp"
#include "erfinv_stage/timing/plan_clock.hpp"
#include "erfinv_stage/timing/step_schedule.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;

TEST(StepGrid, CountsToMillimetresAndHalfAStep) {
  const StepGrid g{2.0, 160.0};
  EXPECT_DOUBLE_EQ(g.position(0), 2.0);
  EXPECT_DOUBLE_EQ(g.position(320), 4.0);
  EXPECT_DOUBLE_EQ(g.position(-160), 1.0);
  EXPECT_DOUBLE_EQ(g.step_mm(), 1.0 / 160);
  // Half a step is 1/320 mm = 3.125 um (+ 1 nm rounding).
  EXPECT_TRUE(g.at(4.0 + 0.003125, 320));
  EXPECT_TRUE(g.at(4.0 - 0.003125, 320));
  EXPECT_FALSE(g.at(4.0 + 0.003127, 320));
  EXPECT_FALSE(g.at(4.0 - 0.003127, 320));
}

TEST(StepGrid, TheScheduleTheDriveAndTheCarriageShareIt) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = step_schedule_from_times(d, -1.0, 10, 0.0, 1.0, {0.1, 0.2}, {1, 1});
  EXPECT_DOUBLE_EQ(s.grid().x_origin, -1.0);
  EXPECT_DOUBLE_EQ(s.grid().steps_per_mm, d.steps_per_mm);
  EXPECT_DOUBLE_EQ(s.position_begin(), d.grid(-1.0).position(10));
  EXPECT_DOUBLE_EQ(s.position_after(1), d.grid(-1.0).position(12));
  CarriagePosition c(d.grid(-1.0), 10);
  EXPECT_DOUBLE_EQ(c.position(), s.position_begin());
  c.set_count(12);
  EXPECT_DOUBLE_EQ(c.position(), s.position_end());
  EXPECT_TRUE(test::throws_naming([&] { c.require_at("plan start x0", 5.0); },
                                  {"plan start x0 = 5", "carriage's position", "half a step"}));
  EXPECT_THROW(CarriagePosition(StepGrid{0.0, 0.0}), InvalidArgument);
  EXPECT_THROW(CarriagePosition(StepGrid{NAN, 160.0}), InvalidArgument);
}

TEST(PlanClock, PlanTimeAndClockTimeRoundTrip) {
  const PlanClock c{1000000000, 0.25};
  EXPECT_DOUBLE_EQ(c.plan_time(1000000000), 0.25);
  EXPECT_DOUBLE_EQ(c.plan_time(1500000000), 0.75);
  EXPECT_EQ(c.clock_ns(0.75), 1500000000);
  EXPECT_EQ(c.clock_ns(0.0), 750000000);
  EXPECT_EQ(c.clock_ns(c.plan_time(1234567891)), 1234567891);
}
