// Servo-rate sampling of a plan (the HAL backend's stream): tick alignment of the exposure, the
// samples against the closed form, and the a T^2/8 interpolation bound.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/polynomial_segment.hpp"
#include "erfinv_stage/timing/servo_samples.hpp"
#include "timing_test_util.hpp"

namespace erfinv_stage {
namespace {

ServoSampling sampling(double T, double lead_periods = 0) {
  ServoSampling s;
  s.period = T;
  s.position_lead = lead_periods * T;
  return s;
}

TEST(ServoSamples, ChordErrorOfConstantAccelerationIsExactlyAT2Over8) {
  // x = a t^2 / 2: the chord over any interval of length T misses it by a T^2/8 at its middle.
  const double a = 4000, T = 0.002;
  const Trajectory move({std::make_shared<PolynomialSegment>(0.0, 0.1, 0.0, 0.0, a)});
  const ServoSampling s = sampling(T);
  const ServoTimeline tl = servo_timeline(move, s);
  EXPECT_NEAR(max_chord_error(move, tl, s, 2), interpolation_error_bound(a, T), 1e-12);
  EXPECT_DOUBLE_EQ(interpolation_error_bound(a, T), a * T * T / 8);
}

TEST(ServoSamples, ErfinvPlanStaysWithinTheBoundAndTheExposureStartsOnATick) {
  const CapturePlan plan = plan_capture(test::short_capture());
  for (double T : {0.00025, 0.001, 0.002}) {
    const ServoSampling s = sampling(T, kStepgenLagPeriods);
    const ExposureWindow w{plan.exposure_start, plan.exposure_end, plan.request.x_eps};
    const ServoTimeline tl = servo_timeline(plan.move, s, w);
    // The shift: in [0, T), and the exposure start exactly on tick trigger_begin.
    EXPECT_GE(tl.shift, 0.0);
    EXPECT_LT(tl.shift, T);
    EXPECT_NEAR(tl.plan_time(tl.trigger_begin), plan.exposure_start, 1e-12) << T;
    EXPECT_NEAR(tl.exposure_start(), plan.exposure_start, 1e-12);
    // tau / T ticks high (+1 for a window that is not a whole number of ticks).
    const double n_high = static_cast<double>(tl.trigger_end - tl.trigger_begin);
    EXPECT_NEAR(n_high, (plan.exposure_end - plan.exposure_start) / T, 1.0) << T;
    // One tick from the move's start to the first at or after its end.
    EXPECT_LE(tl.plan_time(0), plan.move.t_begin());
    EXPECT_GE(tl.plan_time(tl.ticks - 1), plan.move.t_end() - 1e-12);
    EXPECT_LT(tl.plan_time(tl.ticks - 2), plan.move.t_end());
    // Samples: the closed form at t_k + lead, trigger on [begin, end).
    const std::vector<ServoSample> v = servo_samples(plan.move, tl, s);
    ASSERT_EQ(v.size(), tl.ticks);
    for (std::size_t k = 0; k < v.size(); k += 7) {
      EXPECT_EQ(v[k].tick, k);
      EXPECT_DOUBLE_EQ(v[k].t, tl.plan_time(k));
      EXPECT_DOUBLE_EQ(v[k].x, plan.move.state(tl.plan_time(k) + s.position_lead).x);
      EXPECT_EQ(v[k].trigger, k >= tl.trigger_begin && k < tl.trigger_end) << k;
    }
    // The follower's straight lines miss x(t) by no more than a T^2 / 8 (and not by much less:
    // the bound is the one the plan's peak acceleration reaches).
    const double bound = interpolation_error_bound(plan.peak_accel, T);
    const double chord = max_chord_error(plan.move, tl, s);
    EXPECT_LE(chord, bound * (1 + 1e-9)) << T;
    EXPECT_GT(chord, 0.5 * bound) << T;
  }
}

TEST(ServoSamples, APeriodBeyondTheBoundIsRefusedWithOneThatWorks) {
  const CapturePlan plan = plan_capture(test::short_capture());
  ServoSampling s = sampling(0.02);  // a T^2/8 = 0.16 mm, 1.3 px at 8 px/mm
  try {
    check_interpolation_error(plan.peak_accel, s);
    FAIL() << "accepted";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    for (const char* needle : {"servo period", "0.02", "mm (", "px)", "0.05 px", "T <= "})
      EXPECT_NE(what.find(needle), std::string::npos) << needle << " in " << what;
  }
  // The T it names works; a microsecond more does not.
  const double t_max = std::floor(max_servo_period(plan.peak_accel, s.max_interpolation_error()) * 1e6) * 1e-6;
  s.period = t_max;
  EXPECT_NO_THROW(check_interpolation_error(plan.peak_accel, s));
  s.period = t_max + 2e-6;
  EXPECT_THROW(check_interpolation_error(plan.peak_accel, s), InvalidArgument);
}

TEST(ServoSamples, BadSamplingIsRefused) {
  const CapturePlan plan = plan_capture(test::short_capture());
  for (double T : {0.0, -0.001, std::numeric_limits<double>::quiet_NaN(), 5.0}) {
    EXPECT_TRUE(test::throws_naming([&] { servo_timeline(plan.move, sampling(T)); }, {"servo period"})) << T;
  }
  ServoSampling s = sampling(0.001);
  s.max_interpolation_error_px = -1;
  EXPECT_TRUE(test::throws_naming([&] { s.validate(); }, {"max interpolation error"}));
  const ExposureWindow outside{plan.move.t_end() + 1, plan.move.t_end() + 2, 0};
  EXPECT_TRUE(test::throws_naming([&] { servo_timeline(plan.move, sampling(0.001), outside); }, {"exposure start"}));
}

TEST(ServoSamples, CsvHasOneRowPerTickWithPlanTimesFromT0) {
  const CapturePlan plan = plan_capture(test::short_capture());
  const ServoSampling s = sampling(0.001, kStepgenLagPeriods);
  const ServoTimeline tl =
      servo_timeline(plan.move, s, ExposureWindow{plan.exposure_start, plan.exposure_end, plan.request.x_eps});
  std::ostringstream out;
  write_servo_samples_csv(out, servo_samples(plan.move, tl, s), plan.request.t0);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "tick,t_s,x_mm,trigger");
  std::size_t rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, tl.ticks);
}

}  // namespace
}  // namespace erfinv_stage
