#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/motion/motion_fit.hpp"

#include "motion_faults.hpp"

namespace erfinv_stage {
namespace {

using test::FaultyMotion;

std::vector<TrackedDisplacement> observe(const FaultyMotion& m, double t0, double t1, double fps,
                                         double noise_mm, int seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_mm);
  std::vector<TrackedDisplacement> out;
  const double ref = m.x(t0);
  for (double t = t0; t <= t1; t += 1.0 / fps) out.push_back({t, m.x(t) - ref + noise(rng)});
  return out;
}

TEST(MotionFit, RecoversLagScaleAndMissedSteps) {
  const CapturePlan plan = test::lab_plan();
  FaultyMotion m(plan.move);
  m.lag = 0.020;
  m.scale = 1.0 / 1.02;  // true steps_per_mm 2% above nominal
  m.jump_t = plan.exposure_start + 0.1;
  m.jump = -10.0 / 160.0;  // 10 missed 1/160 mm steps
  // 0.02 px tracking noise at 8 px/mm.
  const auto samples = observe(m, plan.exposure_start - 0.25, plan.exposure_end + 0.25, 200.0,
                               0.02 / 8.0, 3);
  const MotionFit fit = fit_motion(plan.move, samples);
  std::printf("latency %.5f s (+-%.5f), scale %.6f (+-%.6f), %zu jumps, rms %.5f mm\n",
              fit.latency, fit.latency_stderr, fit.scale, fit.scale_stderr, fit.jumps.size(),
              fit.residual_rms);
  EXPECT_NEAR(fit.latency, 0.020, 0.001);
  EXPECT_NEAR(fit.scale / m.scale, 1.0, 0.005);
  ASSERT_EQ(fit.jumps.size(), 1u);
  EXPECT_NEAR(fit.jumps[0].size, m.jump, 0.01);
  EXPECT_NEAR(fit.jumps[0].t, m.jump_t, 0.006);
  EXPECT_LT(fit.residual_rms, 0.004);
  EXPECT_EQ(fit.samples_used, static_cast<int>(samples.size()));
  // The model's absolute position is the true one (pivot = the start of the move).
  // (Away from the jump, which the frames place only to within one frame interval.)
  for (double t = plan.exposure_start; t <= plan.exposure_end; t += 0.0137) {
    if (std::abs(t - m.jump_t) < 0.006) continue;
    EXPECT_NEAR(fit.position(plan.move, t), m.x(t), 0.005) << t;
  }
}

TEST(MotionFit, NoFaultGivesIdentityAndNoFalseJumps) {
  const CapturePlan plan = test::lab_plan();
  FaultyMotion m(plan.move);
  const auto samples = observe(m, 0.0, plan.t_final, 100.0, 0.05 / 8.0, 5);
  const MotionFit fit = fit_motion(plan.move, samples);
  EXPECT_NEAR(fit.latency, 0.0, 0.001);
  EXPECT_NEAR(fit.scale, 1.0, 0.001);
  EXPECT_TRUE(fit.jumps.empty()) << fit.jumps.size() << " jumps, first " << fit.jumps[0].size;
}

TEST(MotionFit, NegativeLatencyAndFixedScale) {
  const CapturePlan plan = test::lab_plan();
  FaultyMotion m(plan.move);
  m.lag = -0.012;  // frames stamped late
  MotionFitOptions o;
  o.fit_scale = false;
  const MotionFit fit =
      fit_motion(plan.move, observe(m, plan.exposure_start - 0.3, plan.exposure_end, 150, 0.003, 9), o);
  EXPECT_NEAR(fit.latency, -0.012, 0.001);
  EXPECT_EQ(fit.scale, 1.0);
}

TEST(MotionFit, BadInputNamesTheProblem) {
  const CapturePlan plan = test::lab_plan();
  std::vector<TrackedDisplacement> few{{0.0, 0.0}, {0.1, 0.1}};
  EXPECT_THROW(fit_motion(plan.move, few), InvalidArgument);
  std::vector<TrackedDisplacement> nan(20, {0.0, 0.0});
  for (size_t i = 0; i < nan.size(); ++i) nan[i].t = 0.01 * i;
  nan[5].d = NAN;
  EXPECT_THROW(fit_motion(plan.move, nan), InvalidArgument);
  MotionFitOptions o;
  o.max_latency = -1;
  nan[5].d = 0;
  EXPECT_THROW(fit_motion(plan.move, nan, o), InvalidArgument);
  EXPECT_THROW(fit_motion(Trajectory(), nan), InvalidArgument);
}

}  // namespace
}  // namespace erfinv_stage

namespace erfinv_stage {
namespace {

TEST(MotionFit, PartialWindowOfTheMockCameraStream) {
  // The mock camera's stream covers the exposure +- a margin; a fit from its first part only
  // (e.g. the estimate ran before the stream was complete) must still be right.
  CaptureRequest r;
  r.profile.name = "erfinv";
  r.profile.entry_speed = 40.0;
  r.x0 = 0;
  r.xf = 20;
  r.x_eps = 10;
  r.limits.v_max = 250;
  r.limits.a_max = 20000;
  const CapturePlan plan = plan_capture(r);
  test::FaultyMotion m(plan.move);
  m.lag = 0.020;
  m.scale = 1.0 / 1.02;
  const MotionFit fit =
      fit_motion(plan.move, observe(m, plan.exposure_start - 0.1, plan.exposure_start + 0.27, 200,
                                    0.003 / 8.0, 21));
  std::printf("partial: latency %.5f, scale %.5f, rms %.5f mm, %zu jumps\n", fit.latency, fit.scale,
              fit.residual_rms, fit.jumps.size());
  EXPECT_NEAR(fit.latency, 0.020, 0.001);
  EXPECT_NEAR(fit.scale / m.scale, 1.0, 0.005);
}

TEST(MotionFit, ReportsAStandardErrorForEveryParameterAndTheFTestSupportsARealFault) {
  const CapturePlan plan = test::lab_plan();
  FaultyMotion m(plan.move);
  m.lag = 0.020;
  m.jump_t = plan.exposure_start + 0.1;
  m.jump = -10.0 / 160.0;
  const auto samples = observe(m, plan.exposure_start - 0.25, plan.exposure_end + 0.25, 200.0,
                               0.02 / 8.0, 3);
  const MotionFit fit = fit_motion(plan.move, samples);
  EXPECT_TRUE(fit.unobservable.empty());
  EXPECT_GT(fit.latency_stderr, 0.0);
  EXPECT_LT(fit.latency_stderr, 0.0005);
  EXPECT_GT(fit.scale_stderr, 0.0);
  ASSERT_EQ(fit.jumps.size(), 1u);
  EXPECT_GT(fit.jumps[0].size_stderr, 0.0);
  EXPECT_LT(fit.jumps[0].size_stderr, 0.002);
  EXPECT_NEAR(fit.jumps[0].t_halfwidth, 0.5 / 200.0, 1e-9);
  // |size| is many standard errors: the F-test rejects the executed motion.
  EXPECT_TRUE(fit.comparison.supports_fit) << fit.comparison.summary();
  EXPECT_LT(fit.comparison.p_value, 1e-6);
  EXPECT_EQ(fit.comparison.extra_parameters, 1 + 1 + 2);
  EXPECT_GT(fit.comparison.sse_executed, fit.comparison.sse_fitted);
}

TEST(MotionFit, NoFaultIsConsistentWithTheExecutedMotion) {
  const CapturePlan plan = test::lab_plan();
  FaultyMotion m(plan.move);
  int supported = 0;
  for (int seed = 1; seed <= 20; ++seed) {
    const auto samples = observe(m, plan.exposure_start - 0.05, plan.exposure_end + 0.05, 200.0,
                                 0.05 / 8.0, seed);
    const MotionFit fit = fit_motion(plan.move, samples);
    supported += fit.comparison.supports_fit ? 1 : 0;
    EXPECT_GT(fit.comparison.p_value, 0.0);
  }
  // At the 1e-3 level, 20 noise-only sequences should (almost surely) all be consistent.
  EXPECT_EQ(supported, 0);
}

// Tracking errors that follow the view (neighbouring frames alike): AR(1) noise, rho 0.95, of
// 0.05 px at 8 px/mm. The white-noise F-test calls such frames a fault (14 of 20 in the first
// run); the effective-sample correction does not (0 of 20), and a real 20 ms lag under the same
// noise is still seen.
std::vector<TrackedDisplacement> observe_correlated(const FaultyMotion& m, double t0, double t1,
                                                    double noise_mm, double rho, int seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> white(0.0, noise_mm * std::sqrt(1 - rho * rho));
  std::vector<TrackedDisplacement> out;
  const double ref = m.x(t0);
  double e = std::normal_distribution<double>(0.0, noise_mm)(rng);
  for (double t = t0; t <= t1; t += 1.0 / 200.0) {
    out.push_back({t, m.x(t) - ref + e});
    e = rho * e + white(rng);
  }
  return out;
}

TEST(MotionFit, CorrelatedTrackingErrorsAreNotAFault) {
  const CapturePlan plan = test::lab_plan();
  const FaultyMotion none(plan.move);
  FaultyMotion lag(plan.move);
  lag.lag = 0.020;
  int white_rejects = 0, rejects = 0, lag_seen = 0;
  for (int seed = 1; seed <= 20; ++seed) {
    const double t0 = plan.exposure_start - 0.05, t1 = plan.exposure_end + 0.05;
    const MotionFit fit = fit_motion(plan.move, observe_correlated(none, t0, t1, 0.05 / 8.0, 0.95, seed));
    white_rejects += fit.comparison.p_white < 1e-3 ? 1 : 0;
    rejects += fit.comparison.supports_fit ? 1 : 0;
    EXPECT_GT(fit.comparison.residual_autocorrelation, 0.5) << fit.comparison.summary();
    EXPECT_LT(fit.comparison.effective_samples, 0.3 * fit.samples_used);
    const MotionFit with_lag = fit_motion(plan.move, observe_correlated(lag, t0, t1, 0.05 / 8.0, 0.95, seed));
    lag_seen += with_lag.comparison.supports_fit ? 1 : 0;
    if (!with_lag.comparison.supports_fit || fit.comparison.supports_fit)
      std::printf("seed %d: no fault %s (%zu jumps); lag %s (%zu jumps)\n", seed,
                  fit.comparison.summary().c_str(), fit.jumps.size(),
                  with_lag.comparison.summary().c_str(), with_lag.jumps.size());
    if (seed == 1)
      std::printf("no fault: %s\nlag 20 ms: %s\n", fit.comparison.summary().c_str(),
                  with_lag.comparison.summary().c_str());
  }
  std::printf("of 20: white-noise test rejects %d, corrected %d; lag 20 ms seen %d\n", white_rejects,
              rejects, lag_seen);
  EXPECT_GE(white_rejects, 5) << "the noise is not correlated enough to show the problem";
  EXPECT_LE(rejects, 1);
  // rho 0.95 leaves ~5 effective frames of ~120: the lag's p sits near the 1e-3 level for some
  // seeds (19 of 20 seen in the first run).
  EXPECT_GE(lag_seen, 18);
}

TEST(MotionFit, LatencyAtConstantSpeedIsUnobservableAndHeldAtTheExecutedValue) {
  // The linear profile: the window (and +-40 ms) at constant v_e; a lag is a shift there, which
  // the displacement origin k absorbs.
  CaptureRequest r = test::lab_plan().request;
  r.profile.name = "linear";
  const CapturePlan plan = plan_capture(r);
  FaultyMotion m(plan.move);
  m.lag = 0.020;
  const auto samples = observe(m, plan.exposure_start + 0.01, plan.exposure_end - 0.01, 200.0,
                               0.02 / 8.0, 7);
  const MotionFit fit = fit_motion(plan.move, samples);
  ASSERT_EQ(fit.unobservable.size(), 1u);
  EXPECT_EQ(fit.unobservable[0], "latency");
  EXPECT_EQ(fit.latency, 0.0) << "held at the executed value";
  EXPECT_FALSE(fit.comparison.supports_fit) << fit.comparison.summary();
}

TEST(MotionFit, ScaleWithTooLittleDisplacementIsUnobservable) {
  // A dwell: the carriage rests through the exposure, so frames inside it see no displacement.
  CaptureRequest r = test::lab_plan().request;
  r.profile.name = "dwell";
  const CapturePlan plan = plan_capture(r);
  FaultyMotion m(plan.move);
  const double mid = 0.5 * (plan.exposure_start + plan.exposure_end);
  const auto samples = observe(m, mid - 0.1, mid + 0.1, 200.0, 0.02 / 8.0, 9);
  const MotionFit fit = fit_motion(plan.move, samples);
  EXPECT_NE(std::find(fit.unobservable.begin(), fit.unobservable.end(), "latency"), fit.unobservable.end());
  EXPECT_NE(std::find(fit.unobservable.begin(), fit.unobservable.end(), "scale"), fit.unobservable.end());
  EXPECT_EQ(fit.scale, 1.0);
  EXPECT_FALSE(fit.comparison.supports_fit);
}

}  // namespace
}  // namespace erfinv_stage
