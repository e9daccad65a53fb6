// The RTD optimiser: every limit holds on the planned trajectory (its peaks and a dense
// sampling), it reproduces dwell when nothing binds, it is never worse than a feasible fixed
// profile at the same entry speed, and infeasible limits give the usual error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/core/psf_distance.hpp"
#include "erfinv_stage/design/optimal_rtd.hpp"
#include "window_feasibility.hpp"

using namespace erfinv_stage;

namespace {

OptimalRtdRequest request(double v_e, double gamma = 3) {
  OptimalRtdRequest r;  // Table I geometry, tau 0.5 s, the natural-scene prior, sigma 0.002
  r.capture.profile.tau = 0.5;
  r.capture.profile.gamma = gamma;
  r.capture.profile.entry_speed = v_e;
  return r;
}

double predicted(const OptimalRtdRequest& r, const std::string& name) {
  CaptureRequest c = r.capture;
  c.profile.name = name;
  const CapturePlan plan = plan_capture(c);
  return RestorationErrorPredictor(r.model).predict(psf_from_profile(*plan.profile, 8).kernel).mse;
}

// Every limit on the planned move: its peaks, and dense samples inside the window; the travel
// and t_final_max (0 = none).
::testing::AssertionResult within_limits(const OptimalRtd& o, const StageLimits& l,
                                         double t_final_max = 0) {
  const CapturePlan& p = o.plan;
  const double tol = 1e-9;
  if (t_final_max > 0 && p.t_final > t_final_max)
    return ::testing::AssertionFailure() << "t_f " << p.t_final << " > " << t_final_max;
  if (l.a_max > 0 && p.peak_accel > l.a_max * (1 + tol))
    return ::testing::AssertionFailure() << "peak accel " << p.peak_accel << " > " << l.a_max;
  if (l.v_max > 0 && p.peak_speed > l.v_max * (1 + tol))
    return ::testing::AssertionFailure() << "peak speed " << p.peak_speed << " > " << l.v_max;
  if (p.profile->min_speed() < l.v_min * (1 - tol))
    return ::testing::AssertionFailure() << "window min speed " << p.profile->min_speed();
  for (const TrajectoryState& s : p.move.sample(2e-4)) {
    const bool in_window = s.t >= p.exposure_start && s.t <= p.exposure_end;
    if (l.a_max > 0 && std::fabs(s.a) > l.a_max * (1 + 1e-6))
      return ::testing::AssertionFailure() << "|a| " << s.a << " at t " << s.t;
    if (l.v_max > 0 && s.v > l.v_max * (1 + 1e-6))
      return ::testing::AssertionFailure() << "v " << s.v << " at t " << s.t;
    if (in_window && s.v < l.v_min * (1 - 1e-6))
      return ::testing::AssertionFailure() << "v " << s.v << " < v_min at t " << s.t;
    if (s.v < -1e-9) return ::testing::AssertionFailure() << "reverses at t " << s.t;
    if (s.x < l.travel_min - 1e-9 || s.x > l.travel_max + 1e-9 ||
        s.x < p.request.x0 - 1e-9 || s.x > p.request.xf + 1e-9)
      return ::testing::AssertionFailure() << "x " << s.x << " off the travel at t " << s.t;
  }
  if (std::fabs(p.exposure_end - p.exposure_start - 0.5) > 1e-12)
    return ::testing::AssertionFailure() << "window lasts " << p.exposure_end - p.exposure_start;
  return ::testing::AssertionSuccess();
}

// scripts/test --sanitize builds with ASan + UBSan at -O1, where a design costs many times the
// CPU (the RL predictor's lane kernels; zero padding, an RL run per evaluation, above all): there
// a list of cases keeps every stride-th one, the first included, so each test checks the same
// properties on fewer limit sets (both RL boundaries where its list has both). The normal build
// runs every case.
template <class Case>
std::vector<Case> cases_to_run(const std::vector<Case>& all, std::size_t stride) {
#if defined(__SANITIZE_ADDRESS__)
  std::vector<Case> kept;
  for (std::size_t i = 0; i < all.size(); i += stride) kept.push_back(all[i]);
  return kept;
#else
  (void)stride;
  return all;
#endif
}

// The error a design throws (an empty one, and a test failure, when it throws none).
InvalidArgument design_error(const OptimalRtdRequest& r) {
  try {
    design_optimal_rtd(r);
  } catch (const InvalidArgument& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return InvalidArgument("", 0.0, "");
}

}  // namespace

TEST(OptimalRtd, RespectsEveryLimit) {
  struct Case { double v_e, a_max, v_max, v_min, j_max, gamma; };
  const std::vector<Case> all = {
      {20, 300, 0, 0, 0, 3},    {25, 300, 0, 0, 0, 3},     {40, 1000, 0, 0, 0, 3},
      {20, 300, 30, 0, 0, 3},   {50, 2000, 60, 0, 1e5, 3}, {25, 300, 0, 5, 0, 3},
      {30, 1000, 0, 8, 0, 3},   {25, 0, 0, 20, 0, 6},      {50, 1000, 0, 20, 0, 6},
      {15, 0, 0, 0, 0, 3},      {100, 5000, 150, 0, 0, 2},
  };
  for (const Case& c : cases_to_run(all, 3)) {
    SCOPED_TRACE(testing::Message() << "v_e " << c.v_e << " a_max " << c.a_max << " v_max "
                                    << c.v_max << " v_min " << c.v_min << " gamma " << c.gamma);
    OptimalRtdRequest r = request(c.v_e, c.gamma);
    r.capture.limits.a_max = c.a_max;
    r.capture.limits.v_max = c.v_max;
    r.capture.limits.v_min = c.v_min;
    r.capture.limits.j_max = c.j_max;
    OptimalRtd o;
    try {
      o = design_optimal_rtd(r);
    } catch (const InvalidArgument& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    EXPECT_EQ(o.plan.profile->name(), "optimal");
    EXPECT_NEAR(o.plan.profile->entry_speed(), c.v_e, 1e-6 * c.v_e);
    // Without a_max the window keeps to the default bound (dwell's, at least parabolic's).
    const double a = c.a_max > 0 ? c.a_max : 1.001 * std::max(c.v_e * c.v_e / (2 * c.gamma),
                                                              8 * c.gamma / 0.25);
    EXPECT_LE(o.plan.peak_accel_window, a * (1 + 1e-9));
    EXPECT_TRUE(within_limits(o, r.capture.limits));
    // The spec alone rebuilds the same plan (what a stage driver does from the message).
    CaptureRequest again = r.capture;
    again.profile = o.spec;
    EXPECT_DOUBLE_EQ(plan_capture(again).t_final, o.plan.t_final);
  }
}

// With nothing binding the window's acceleration defaults to dwell's own, and the only window
// that lasts tau within it is dwell's: the optimiser finds it.
TEST(OptimalRtd, ReproducesDwellWhenNothingBinds) {
  for (double v_e : {30.0, 50.0, 100.0}) {
    SCOPED_TRACE(testing::Message() << "v_e " << v_e);
    const OptimalRtdRequest r = request(v_e);
    const OptimalRtd o = design_optimal_rtd(r);
    CaptureRequest c = r.capture;
    c.profile.name = "dwell";
    const CapturePlan dwell = plan_capture(c);
    const cv::Mat a = psf_from_profile(*o.plan.profile, 8).kernel;
    const cv::Mat b = psf_from_profile(*dwell.profile, 8).kernel;
    EXPECT_LT(psf_l1_distance(a, b), 0.01);
    // Within 1 % (the default bound's 0.1 % allowance, for the crawl, may buy a little).
    EXPECT_NEAR(o.predicted.mse / predicted(r, "dwell"), 1.0, 0.01);
    EXPECT_LE(o.predicted.mse, predicted(r, "dwell") * (1 + 1e-3));
    EXPECT_NEAR(o.plan.peak_accel_window, dwell.peak_accel_window, 0.002 * dwell.peak_accel_window);
    EXPECT_NEAR(o.plan.t_final, dwell.t_final, 1e-9);
    EXPECT_NE(o.active.find("rest at x_eps"), std::string::npos) << o.active;
  }
}

// Never worse than a fixed profile that fits the same limits at the same entry speed, for the
// prior and for a steeper scene (the held-out photographs' fit, exponent 2.71), both RL models.
TEST(OptimalRtd, BeatsTheFixedProfilesItCompetesWith) {
  struct Case { double v_e, a_max, v_min, gamma; bool steep; RlBoundary boundary; };
  const auto Z = RlBoundary::Zero, S = RlBoundary::Symmetric;
  const std::vector<Case> all = {
      {20, 300, 0, 3, false, S}, {25, 1000, 0, 3, false, S}, {15, 0, 0, 3, false, S},
      {20, 0, 0, 3, false, S},   {50, 5000, 0, 3, false, S}, {25, 1000, 5, 3, false, S},
      {15, 0, 0, 3, true, S},    {20, 0, 0, 3, true, Z},     {25, 0, 20, 6, true, Z},
      {50, 0, 20, 8, true, S}};
  for (const Case& c : cases_to_run(all, 4)) {  // sanitizers: 3 of 10, one with zero padding
    SCOPED_TRACE(testing::Message() << "v_e " << c.v_e << " a_max " << c.a_max << " v_min "
                                    << c.v_min << " gamma " << c.gamma << " steep " << c.steep
                                    << " zero " << (c.boundary == Z));
    OptimalRtdRequest r = request(c.v_e, c.gamma);
    r.capture.limits.a_max = c.a_max;
    r.capture.limits.v_min = c.v_min;
    r.model.boundary = c.boundary;
    if (c.steep) r.model.scene.exponent = 2.71, r.model.scene.amplitude = 1.34e-4;
    const OptimalRtd o = design_optimal_rtd(r);
    int compared = 0;
    for (const char* name : {"erfinv", "parabolic_rtd", "dwell", "gaussian"}) {
      double fixed;
      try {
        fixed = predicted(r, name);
      } catch (const InvalidArgument&) {
        continue;  // ruled out by the limits
      }
      ++compared;
      EXPECT_LE(o.predicted.mse, fixed * (1 + 1e-3)) << name;
    }
    EXPECT_GE(compared, 1);
  }
}

namespace {

// The limit sets of the recommendation study (docs/recommendation.md section 4): unconstrained,
// a_max 300 and v_min 20 (gamma 6 and 8), at the study's entry speeds where a window entered
// there exists, both RL boundaries, the held-out photographs' spectrum.
struct StudyCase {
  const char* set;
  double v_e, a_max, v_min, gamma;
  RlBoundary boundary;
};

std::vector<StudyCase> study_cases() {
  std::vector<StudyCase> out;
  for (RlBoundary b : {RlBoundary::Zero, RlBoundary::Symmetric}) {
    for (double v : {15.0, 25.0, 50.0}) out.push_back({"unconstrained", v, 0, 0, 3, b});
    for (double v : {15.0, 20.0, 25.0}) out.push_back({"a_max 300", v, 300, 0, 3, b});
    out.push_back({"a_max 300", 50, 300, 0, 5, b});
    out.push_back({"v_min 20", 25, 0, 20, 6, b});
    out.push_back({"v_min 20", 50, 0, 20, 8, b});
  }
  return out;
}

OptimalRtdRequest study_request(const StudyCase& c) {
  OptimalRtdRequest r = request(c.v_e, c.gamma);
  r.capture.limits.a_max = c.a_max;
  r.capture.limits.v_min = c.v_min;
  r.model.boundary = c.boundary;
  r.model.scene.exponent = 2.71, r.model.scene.amplitude = 1.34e-4;
  r.free_entry = true;
  return r;
}

}  // namespace

// With a free entry speed the optimiser's predicted error is at most that of every fixed
// candidate the same limits allow: linear and parabolic at their own speeds, parabolic_rtd,
// erfinv and dwell at v_e (the rows of erfinv_experiment and erfinv_plan --recommend). At v_min
// 20, gamma 6, zero padding, a window entered at exactly 25 mm/s is 0.07 % worse than linear's
// 24 mm/s: entering slower is what lets it match linear.
TEST(OptimalRtd, FreeEntryIsNeverWorseThanAFeasibleFixedCandidate) {
  for (const StudyCase& c : cases_to_run(study_cases(), 10)) {  // sanitizers: one per boundary
    SCOPED_TRACE(testing::Message() << c.set << ", v_e " << c.v_e << ", gamma " << c.gamma
                                    << ", RL " << (c.boundary == RlBoundary::Zero ? "zero" : "symmetric"));
    const OptimalRtdRequest r = study_request(c);
    const OptimalRtd o = design_optimal_rtd(r);
    int compared = 0;
    for (const char* name : {"linear", "parabolic", "parabolic_rtd", "erfinv", "dwell"}) {
      double fixed;
      try {
        fixed = predicted(r, name);
      } catch (const InvalidArgument&) {
        continue;  // ruled out by the limits
      }
      ++compared;
      // 1e-5: the optimiser's PSF is rasterised from its CDF in double, the fixed ones' from
      // their own closed forms; far below the recommendation's 0.1 % tie.
      EXPECT_LE(o.predicted.mse, fixed * (1 + 1e-5)) << name << ": optimal entered at "
                                                     << o.entry_speed << " mm/s";
    }
    EXPECT_GE(compared, 1);
  }
}

// The free-entry designs of the study and a few tighter sets keep every limit on the planned
// move (peaks and dense samples: a_max, v_max, v_min in the window, travel, t_final_max), enter
// within [v_min, v_e], and the spec alone rebuilds the plan.
TEST(OptimalRtd, FreeEntryRespectsEveryLimit) {
  struct Extra { double v_max, j_max, x0, t_final_max; };
  std::vector<std::pair<StudyCase, Extra>> cases;
  for (const StudyCase& c : study_cases())
    if (c.boundary == RlBoundary::Symmetric) cases.push_back({c, {0, 0, 0, 0}});
  const auto S = RlBoundary::Symmetric;
  cases.push_back({{"v_max 30", 20, 300, 0, 3, S}, {30, 0, 0, 0}});
  cases.push_back({{"v_max 60, j_max", 50, 2000, 0, 3, S}, {60, 1e5, 0, 0}});
  cases.push_back({{"v_min 20, a_max 1000, short travel", 50, 1000, 20, 6, S}, {0, 0, 50, 0}});
  cases.push_back({{"a_max 300, t_final_max", 25, 300, 0, 3, S}, {0, 0, 0, 8}});
  for (const auto& [c, x] : cases_to_run(cases, 4)) {
    SCOPED_TRACE(testing::Message() << c.set << ", v_e " << c.v_e << ", gamma " << c.gamma);
    OptimalRtdRequest r = study_request(c);
    r.capture.limits.v_max = x.v_max;
    r.capture.limits.j_max = x.j_max;
    r.capture.x0 = x.x0;
    r.capture.limits.travel_min = x.x0;
    r.capture.limits.travel_max = 120;
    r.t_final_max = x.t_final_max;
    OptimalRtd o;
    try {
      o = design_optimal_rtd(r);
    } catch (const InvalidArgument& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    EXPECT_TRUE(within_limits(o, r.capture.limits, x.t_final_max));
    EXPECT_NEAR(o.plan.profile->entry_speed(), o.entry_speed, 1e-9 * o.entry_speed);
    EXPECT_LE(o.entry_speed, std::max(c.v_e, 4 * c.gamma / 0.5) * (1 + 1e-12));
    EXPECT_GE(o.entry_speed, c.v_min);
    const double a = c.a_max > 0 ? c.a_max : o.acceleration_bound;
    EXPECT_LE(o.plan.peak_accel_window, a * (1 + 1e-9));
    CaptureRequest again = r.capture;
    again.profile = o.spec;
    EXPECT_DOUBLE_EQ(plan_capture(again).t_final, o.plan.t_final);
  }
}

TEST(OptimalRtd, InfeasibleLimitsNameTheBindingLimitAndTheNearestValue) {
  // a_max 300 cannot slow a 50 mm/s entry down to last tau: it can stop from sqrt(2 a gamma).
  OptimalRtdRequest r = request(50);
  r.capture.limits.a_max = 300;
  {
    const InvalidArgument e = design_error(r);
    EXPECT_EQ(e.parameter(), "entry_speed");
    EXPECT_NE(std::string(e.what()).find("a_max = 300"), std::string::npos) << e.what();
    EXPECT_NEAR(e.nearest_feasible(), std::sqrt(2 * 300.0 * 3), 0.01);  // less the crawl
    EXPECT_LT(e.nearest_feasible(), std::sqrt(2 * 300.0 * 3));
    r.capture.profile.entry_speed = e.nearest_feasible();
    EXPECT_TRUE(within_limits(design_optimal_rtd(r), r.capture.limits));
  }
  // v_min above 2 gamma / tau: no window of 6 mm lasts 0.5 s at >= 20 mm/s.
  r = request(25);
  r.capture.limits.a_max = 1000;
  r.capture.limits.v_min = 20;
  {
    const InvalidArgument e = design_error(r);
    EXPECT_EQ(e.parameter(), "v_min");
    EXPECT_GT(e.nearest_feasible(), 0);
    EXPECT_LE(e.nearest_feasible(), 12 + 1e-9);
    r.capture.limits.v_min = e.nearest_feasible();
    EXPECT_TRUE(within_limits(design_optimal_rtd(r), r.capture.limits));
  }
  // v_max below the average speed 2 gamma / tau.
  r = request(10);
  r.capture.limits.v_max = 10;
  r.capture.limits.a_max = 1000;
  {
    const InvalidArgument e = design_error(r);
    EXPECT_EQ(e.parameter(), "v_max");
    EXPECT_DOUBLE_EQ(e.nearest_feasible(), 12);
  }
  // An entry above v_max, below v_min.
  r = request(50);
  r.capture.limits.v_max = 40;
  EXPECT_THROW(design_optimal_rtd(r), InvalidArgument);
  r = request(5);
  r.capture.limits.v_min = 8;
  EXPECT_THROW(design_optimal_rtd(r), InvalidArgument);
  // The approach: a_max too low for the entry speed over x_eps - gamma - x0 = 57 mm is the
  // planner's error; t_final_max too short.
  r = request(40);
  r.capture.limits.a_max = 300;
  r.capture.x0 = 56.9;
  EXPECT_THROW(design_optimal_rtd(r), InvalidArgument);
  r = request(40);
  r.t_final_max = 1.0;
  {
    const InvalidArgument e = design_error(r);
    EXPECT_EQ(e.parameter(), "t_final");
  }
  r = request(NAN);
  EXPECT_THROW(design_optimal_rtd(r), InvalidArgument);
  r = request(40);
  r.px_per_mm = 0;
  EXPECT_THROW(design_optimal_rtd(r), InvalidArgument);
}

TEST(OptimalRtd, IsDeterministic) {
  OptimalRtdRequest r = request(20);
  r.capture.limits.a_max = 300;
  const OptimalRtd a = design_optimal_rtd(r), b = design_optimal_rtd(r);
  EXPECT_EQ(a.spec.table_y, b.spec.table_y);
  EXPECT_EQ(a.spec.table_value, b.spec.table_value);
}

TEST(WindowFeasibility, SlowestAndFastestHalfWindows) {
  // Braking at 100 mm/s^2 from 20 mm/s to 10 mm/s takes 0.1 s over 1.5 mm, then 1.5 mm at 10.
  EXPECT_NEAR(slowest_half_window(20, 3, {100, 10, 0}), 0.1 + 0.15, 1e-12);
  // It can stop (v_lo 0): no slowest time.
  EXPECT_TRUE(std::isinf(slowest_half_window(20, 3, {100, 0, 0})));
  // It cannot stop: from 50 at 100 mm/s^2 over 3 mm the speed only falls to sqrt(1900).
  EXPECT_NEAR(slowest_half_window(50, 3, {100, 0, 0}), (50 - std::sqrt(1900.0)) / 100, 1e-12);
  // Accelerating at 100 from 20 to the v_max 30 (2.5 mm), then 0.5 mm at 30.
  EXPECT_NEAR(fastest_half_window(20, 3, {100, 0, 30}), 0.1 + 0.5 / 30, 1e-12);
  EXPECT_NEAR(fastest_half_window(20, 3, {100, 0, 0}), (std::sqrt(1000.0) - 20) / 100, 1e-12);
  EXPECT_NO_THROW(require_feasible_window(0.5, 3, 20, StageLimits{}, 1e-3));
}
