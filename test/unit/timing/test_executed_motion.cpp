// The executed trajectory: edges -> carriage samples on the clock, resampled on plan time every
// dt (end once), and its velocity by the one finite difference (one-sided at the ends).
#include <gtest/gtest.h>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/timing/executed_motion.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;

namespace {

constexpr std::int64_t kStart = 5000000000;

}  // namespace

TEST(ExecutedMotion, OpenLoopIsTheCommandedCountAtEachActualStepEdge) {
  DriveConfig d = test::fast_drive();
  const StepSchedule s = step_schedule_from_times(d, 1.0, 8, 0.0, 0.01, {0.001, 0.002, 0.004}, {1, 1, -1});
  ExecutionResult r;
  r.start_ns = kStart;
  // Actual edges 3 us late; a DIR and an inactive STEP edge carry no position.
  r.edges = {{0, kStart + 900000, DriveLine::kDir, true, false, 0},
             {0, kStart + 1003000, DriveLine::kStep, true, false, 0},
             {0, kStart + 1008000, DriveLine::kStep, false, false, 0},
             {0, kStart + 2003000, DriveLine::kStep, true, false, 1},
             {0, kStart + 4003000, DriveLine::kStep, true, false, 2}};
  const std::vector<MotionSample> m = executed_motion(s, r);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0].t_ns, kStart);
  EXPECT_DOUBLE_EQ(m[0].x, 1.0 + 8.0 / 800);
  EXPECT_EQ(m[1].t_ns, kStart + 1003000);
  EXPECT_DOUBLE_EQ(m[1].x, 1.0 + 9.0 / 800);
  EXPECT_DOUBLE_EQ(m[2].x, 1.0 + 10.0 / 800);
  EXPECT_DOUBLE_EQ(m[3].x, 1.0 + 9.0 / 800);
  // Stop-ramp steps (step -1) keep the count; the last sample shows the final count.
  r.edges.push_back({0, kStart + 5003000, DriveLine::kStep, true, true, -1});
  r.ramp_steps = 1;
  r.final_count = 8;
  const std::vector<MotionSample> stopped = executed_motion(s, r);
  ASSERT_EQ(stopped.size(), 5u);
  EXPECT_DOUBLE_EQ(stopped.back().x, 1.0 + 8.0 / 800);
}

TEST(ExecutedMotion, FramePulsesAreNotTheExposure) {
  // pulse_train: frame pulses around the exposure; the exposure is the long pulse only.
  const PlanClock clock{kStart, 0.0};
  ExecutionResult r;
  r.start_ns = kStart;
  r.trigger_rise_ns = kStart + 20000000;
  r.trigger_fall_ns = kStart + 30000000;
  r.edges = {{0, kStart + 10000000, DriveLine::kTrigger, true, false, kFramePulseStep},
             {0, kStart + 11000000, DriveLine::kTrigger, false, false, kFramePulseStep},
             {0, kStart + 20000000, DriveLine::kTrigger, true, false, -1},
             {0, kStart + 30000000, DriveLine::kTrigger, false, false, -1},
             {0, kStart + 39000000, DriveLine::kTrigger, true, false, kFramePulseStep}};
  CapturePlan plan;
  const std::vector<MotionSample> m = {{kStart, 0.0}, {kStart + 50000000, 1.0}};
  const ExecutedCapture e = executed_capture(plan, m, r, clock, 0.001);
  EXPECT_NEAR(e.exposure_start, 0.02, 1e-12);
  EXPECT_NEAR(e.exposure_end, 0.03, 1e-12);
  ASSERT_EQ(e.frame_starts.size(), 1u);  // the last pulse has no fall (a stop cut it): dropped
  EXPECT_NEAR(e.frame_starts[0], 0.010, 1e-12);
  EXPECT_NEAR(e.frame_ends[0], 0.011, 1e-12);
}

TEST(ResampleMotion, EveryDtOnPlanTimeEndOnceLinearBetweenSamples) {
  // Plan time 2 s is clock kStart; the carriage goes 0 -> 10 mm over 1 s, then rests.
  const PlanClock clock{kStart, 2.0};
  const std::vector<MotionSample> m = {{kStart, 0.0}, {kStart + 1000000000, 10.0}};
  const std::vector<TrajectoryState> s = resample_motion(m, clock, 3.1, 0.25);
  // 2.0, 2.25, ..., 3.0, then the end 3.1 once (rest up to the plan's end).
  ASSERT_EQ(s.size(), 6u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_DOUBLE_EQ(s[i].t, 2.0 + 0.25 * i);
    EXPECT_NEAR(s[i].x, 2.5 * i, 1e-9);
  }
  EXPECT_DOUBLE_EQ(s[5].t, 3.1);
  EXPECT_DOUBLE_EQ(s[5].x, 10.0);
  // Velocity: 10 mm/s from the first sample on (one-sided there, not 0), central inside;
  // the rest at the end shows as the one-sided 0.
  EXPECT_NEAR(s[0].v, 10.0, 1e-9);
  EXPECT_NEAR(s[2].v, 10.0, 1e-9);
  EXPECT_NEAR(s[4].v, (10.0 - 7.5) / (3.1 - 2.75), 1e-9);
  EXPECT_NEAR(s[5].v, 0.0, 1e-9);
  EXPECT_NEAR(s[0].a, 0.0, 1e-6);
}

TEST(ResampleMotion, StepsAtOneTimeTakeTheLastAndBadInputIsRefused) {
  const PlanClock clock{0, 0.0};
  // Two samples at 0.5 s (a step at that instant): before it 0, from it on 1.
  const std::vector<MotionSample> m = {{0, 0.0}, {500000000, 0.0}, {500000000, 1.0}, {1000000000, 1.0}};
  const std::vector<TrajectoryState> s = resample_motion(m, clock, 0.0, 0.25);
  ASSERT_EQ(s.size(), 5u);
  EXPECT_DOUBLE_EQ(s[1].x, 0.0);
  EXPECT_DOUBLE_EQ(s[2].x, 1.0);
  EXPECT_DOUBLE_EQ(s[4].t, 1.0);
  EXPECT_THROW(resample_motion({}, clock, 1.0, 0.25), InvalidArgument);
  EXPECT_THROW(resample_motion(m, clock, 1.0, 0.0), InvalidArgument);
  EXPECT_THROW(resample_motion(m, clock, NAN, 0.25), InvalidArgument);
}

TEST(ExecutedCapture, TriggerEdgesOnPlanTimeAndThePlansCentre) {
  const CapturePlan plan = plan_capture(test::short_capture());
  const PlanClock clock{kStart, plan.move.t_begin()};
  ExecutionResult r;
  r.trigger_rise_ns = clock.clock_ns(plan.exposure_start);
  r.trigger_fall_ns = -1;  // aborted before the fall: the window is the rise alone
  r.trigger_rise_x = 7.0;
  const std::vector<MotionSample> m = {{kStart, 0.0}, {clock.clock_ns(plan.move.t_end()), 20.0}};
  const ExecutedCapture e = executed_capture(plan, m, r, clock, 0.001);
  EXPECT_TRUE(e.exposed);
  EXPECT_NEAR(e.exposure_start, plan.exposure_start, 1e-9);
  EXPECT_DOUBLE_EQ(e.exposure_end, e.exposure_start);
  EXPECT_DOUBLE_EQ(e.exposure_start_x, 7.0);
  EXPECT_DOUBLE_EQ(e.t_center, plan.t_center);
  EXPECT_NEAR(e.t_final, plan.move.t_end(), 1e-9);
  EXPECT_DOUBLE_EQ(e.samples.back().x, 20.0);
  r.trigger_rise_ns = -1;
  EXPECT_FALSE(executed_capture(plan, m, r, clock, 0.001).exposed);
}
