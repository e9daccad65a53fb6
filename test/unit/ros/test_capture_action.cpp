// The Capture action's conversions (a goal's restore options, the report) and the measured
// trajectory message of a motion estimate.
#include "erfinv_stage/ros/capture_action.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/ros/conversions.hpp"

namespace erfinv_stage {
namespace {

TEST(CaptureAction, GoalZerosKeepTheConfiguredOptions) {
  RestoreOptions defaults;
  defaults.iterations = 17;
  defaults.boundary = RlBoundary::Periodic;
  defaults.damping = 0.02;
  defaults.threads = 3;
  const RestoreOptions o = restore_options(CaptureGoal(), defaults);
  EXPECT_EQ(o.iterations, 17);
  EXPECT_EQ(o.boundary, RlBoundary::Periodic);
  EXPECT_EQ(o.damping, 0.02);
  EXPECT_FALSE(o.accelerate);
  EXPECT_EQ(o.threads, 3);
}

TEST(CaptureAction, GoalValuesWin) {
  CaptureGoal goal;
  goal.iterations = 5;
  goal.boundary = "zero";
  goal.damping = 0.1;
  goal.accelerate = true;
  const RestoreOptions o = restore_options(goal, RestoreOptions{});
  EXPECT_EQ(o.iterations, 5);
  EXPECT_EQ(o.boundary, RlBoundary::Zero);
  EXPECT_EQ(o.damping, 0.1);
  EXPECT_TRUE(o.accelerate);
}

TEST(CaptureAction, BadGoalValuesAreRefused) {
  CaptureGoal goal;
  goal.iterations = 4000000000u;  // beyond int, and beyond the bound
  EXPECT_THROW(restore_options(goal, RestoreOptions{}), InvalidArgument);
  goal = CaptureGoal();
  goal.damping = -1;
  EXPECT_THROW(restore_options(goal, RestoreOptions{}), InvalidArgument);
  goal = CaptureGoal();
  goal.boundary = "mirror";
  EXPECT_THROW(restore_options(goal, RestoreOptions{}), InvalidArgument);
}

TEST(CaptureAction, Report) {
  CaptureReport r = empty_report();
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(std::isnan(r.mse_blurred) && std::isnan(r.psnr_restored_refined));
  const auto phases = named_phase_times(r.phase_ms);
  ASSERT_EQ(phases.size(), 12u);  // CapturePhaseTimes.msg: ten phases, the latency, the compare start
  for (const auto& [name, ms] : phases) EXPECT_TRUE(std::isnan(ms)) << name << ": unknown until measured";
  EXPECT_EQ(phases.front().first, "plan");
  EXPECT_EQ(phases.back().first, "exposure_end_to_compare");
  CapturePhaseTimes ms;
  ms.plan = 1, ms.positioning = 2, ms.move = 3, ms.move_after_exposure = 4, ms.image = 5;
  ms.estimate = 6, ms.deblur = 7, ms.publish = 8, ms.compare = 9, ms.save = 10;
  ms.exposure_end_to_restored = 11, ms.exposure_end_to_compare = 12;
  double expected = 1;
  for (const auto& [name, v] : named_phase_times(ms)) EXPECT_EQ(v, expected++) << name;
  StageTrajectory plan;
  plan.trajectory_id = "plan-1-erfinv";
  plan.spec.profile = "erfinv";
  plan.delta = 0.5;
  plan.t_final = 2.5;
  plan.control_effort = 7;
  record_plan(plan, r);
  EXPECT_EQ(r.trajectory_id, "plan-1-erfinv");
  EXPECT_EQ(r.profile, "erfinv");
  EXPECT_EQ(r.t_final, 2.5);
  CaptureEvaluation e;
  e.mse_blurred = 0.01;
  e.restorations.resize(1);
  e.restorations[0].psf_source = "expected";
  e.restorations[0].mse = 0.004;
  record_evaluation(e, r);
  EXPECT_EQ(r.mse_blurred, 0.01);
  EXPECT_EQ(r.mse_restored_expected, 0.004);
  EXPECT_TRUE(std::isnan(r.mse_restored_refined)) << "no refined restoration";
  EXPECT_TRUE(std::isnan(r.mse_restored_executed)) << "no executed restoration";
  e.restorations.resize(3);
  e.restorations[1].psf_source = "executed";
  e.restorations[1].mse = 0.003;
  e.restorations[2].psf_source = "measured";
  e.restorations[2].mse = 0.002;
  record_evaluation(e, r);
  EXPECT_EQ(r.mse_restored_expected, 0.004);
  EXPECT_EQ(r.mse_restored_executed, 0.003);
  EXPECT_EQ(r.mse_restored_refined, 0.002) << "the last one is the PSF used";
}

TEST(MeasuredMsg, SamplesDerivativesAndTheFit) {
  StageTrajectory commanded;
  commanded.header.frame_id = "stage_base";
  commanded.trajectory_id = "id";
  commanded.t_center = 1.0;
  commanded.t_final = 2.0;
  commanded.peak_speed = 100;
  MotionEstimate est;
  est.fitted = true;
  est.fit.latency = 0.01;
  est.fit.scale = 0.98;
  for (int i = 0; i <= 10; ++i) {  // x = 5 t^2
    est.t.push_back(0.9 + 0.02 * i);
    est.x.push_back(5 * est.t.back() * est.t.back());
  }
  const StageTrajectory m = to_measured_msg(commanded, est, ExposureWindow{0.9, 1.1, 6.05});
  EXPECT_EQ(m.kind, StageTrajectory::KIND_MEASURED);
  EXPECT_EQ(m.header.frame_id, "stage_base");
  EXPECT_EQ(m.trajectory_id, "id");
  ASSERT_EQ(m.v.size(), 11u);
  EXPECT_NEAR(m.v[5], 10 * est.t[5], 1e-9);  // central differences are exact for a parabola
  EXPECT_NEAR(m.a[5], 10.0, 1e-6);
  EXPECT_NEAR(m.v[0], 5 * (est.t[1] + est.t[0]), 1e-9);  // one-sided at the ends
  EXPECT_DOUBLE_EQ(m.exposure_start, 0.9);
  EXPECT_DOUBLE_EQ(m.exposure_end_x, est.x.back());
  EXPECT_DOUBLE_EQ(m.t_center, 1.01);
  EXPECT_DOUBLE_EQ(m.t_final, 2.01);
  EXPECT_DOUBLE_EQ(m.peak_speed, 98.0);
  est.fitted = false;
  EXPECT_THROW(to_measured_msg(commanded, est, ExposureWindow{}), InvalidArgument);
}

}  // namespace
}  // namespace erfinv_stage
