#include <gtest/gtest.h>

#include <string>

#include "erfinv_stage/timing/schedule_validation.hpp"
#include "erfinv_stage/timing/step_schedule.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;

namespace {
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
}  // namespace

TEST(ScheduleValidation, PlanWithinTheDrivePasses) {
  const StepSchedule s = build_step_schedule(plan_capture(test::short_capture()), test::fast_drive());
  EXPECT_NO_THROW(validate_step_schedule(s));
}

TEST(ScheduleValidation, TooFastNamesFirstStepTimeAndLargestSpeed) {
  DriveConfig d = test::fast_drive();
  d.max_step_rate = 40000;  // 50 mm/s at 800 steps/mm
  Trajectory move(test::trapezoid(0.0, 0.0, 5.0, 80.0, 4000.0));
  const StepSchedule s = build_step_schedule(move, d, 0.0, 0);
  // The first step faster than 50 mm/s: where the ramp passes 50 mm/s (exact in closed form).
  std::size_t first = 0;
  for (std::size_t k = 1; k < s.size(); ++k)
    if (s.t[k] - s.t[k - 1] < d.min_step_interval()) { first = k; break; }
  ASSERT_GT(first, 0u);
  try {
    validate_step_schedule(s);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(contains(msg, "step " + std::to_string(first) + " at t = ")) << msg;
    EXPECT_TRUE(contains(msg, number(s.t[first]))) << msg;
    EXPECT_TRUE(contains(msg, "at most 50 mm/s")) << msg;
    EXPECT_NEAR(e.nearest_feasible(), 50.0, 1e-9);
    EXPECT_GT(e.value(), 50.0);
  }
  d.max_step_rate = 80 * 800 * 1.01;
  EXPECT_NO_THROW(validate_step_schedule(build_step_schedule(move, d, 0.0, 0)));
}

TEST(ScheduleValidation, PulseWidthLimitsTheStepInterval) {
  DriveConfig d = test::fast_drive();
  d.max_step_rate = 1e6;
  d.step_pulse_width = 10e-6;
  d.min_pulse_width = 10e-6;  // 20 us per step: 62.5 mm/s at 800 steps/mm
  EXPECT_NEAR(d.max_speed(), 62.5, 1e-9);
  Trajectory move(test::trapezoid(0.0, 0.0, 5.0, 70.0, 4000.0));
  EXPECT_THROW(validate_step_schedule(build_step_schedule(move, d, 0.0, 0)), InvalidArgument);
}

TEST(ScheduleValidation, DirSetupAndHoldAreChecked) {
  DriveConfig d = test::fast_drive();
  d.dir_setup = 20e-6;
  d.dir_hold = 20e-6;
  // Two steps up, then one down only 30 us later: setup + hold need 40 us.
  StepSchedule s = step_schedule_from_times(d, 0.0, 0, 0.0, 1.0, {1e-3, 2e-3, 2.03e-3}, {1, 1, -1});
  try {
    validate_step_schedule(s);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(contains(msg, "step 2 at t = 0.00203 s: DIR")) << msg;
    EXPECT_TRUE(contains(msg, "mm/s")) << msg;
  }
  s = step_schedule_from_times(d, 0.0, 0, 0.0, 1.0, {1e-3, 2e-3, 2.05e-3}, {1, 1, -1});
  EXPECT_NO_THROW(validate_step_schedule(s));
  EXPECT_NEAR(s.dir_changes.at(0).t, 2.025e-3, 1e-12);  // midway through the allowed window
}

TEST(ScheduleValidation, NonIncreasingTimesAreRejected) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = step_schedule_from_times(d, 0.0, 0, 0.0, 1.0, {1e-3, 1e-3}, {1, 1});
  EXPECT_THROW(validate_step_schedule(s), InvalidArgument);
  EXPECT_THROW(step_schedule_from_times(d, 0.0, 0, 0.0, 1.0, {NAN}, {1}), InvalidArgument);
}

TEST(DriveConfig, StepsPerMmFromTheMotor) {
  EXPECT_DOUBLE_EQ(DriveConfig::from_motor(200, 8, 5).steps_per_mm, 320.0);
  DriveConfig d;
  d.step_pulse_width = d.min_pulse_width / 2;
  EXPECT_THROW(d.validate(), InvalidArgument);
  d = DriveConfig{};
  d.direction_polarity = 0;
  EXPECT_THROW(d.validate(), InvalidArgument);
}

// Fuzz finding (fuzz_step_schedule): step times of 1e299 s passed validation (finite) and went
// on to the tick conversions. The engine counts whole ns from t_begin, exact to 2^53 ns: an
// edge beyond that, or a drive timing longer, is refused naming it and the range.
TEST(ScheduleValidation, EdgesBeyondTheEngineClockRangeAreRefused) {
  const DriveConfig d = test::fast_drive();
  EXPECT_NO_THROW(validate_step_schedule(step_schedule_from_times(d, 0, 0, 0, 9e6, {1e-3, 8e6}, {1, 1})));
  try {
    validate_step_schedule(step_schedule_from_times(d, 0, 0, 0, 10, {1e-3, 1e299}, {1, 1}));
    ADD_FAILURE() << "accepted a step at 1e299 s";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("step 1 at t = 1e+299 s: time"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("step engine's clock range"), std::string::npos) << e.what();
  }
  EXPECT_THROW(validate_step_schedule(step_schedule_from_times(d, 0, 0, 0, 1e300, {1e-3}, {1})),
               InvalidArgument);  // t_end
  DriveConfig slow = d;
  slow.dir_hold = 1e300;
  EXPECT_THROW(slow.validate(), InvalidArgument);
  slow = d;
  slow.max_step_rate = 1e-300;
  EXPECT_THROW(slow.validate(), InvalidArgument);
}
