// The capture planner: the paper's timing, whole-move continuity and limits, the approach
// policies, feasibility errors with nearest feasible values, and random property tests.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "approach_planner.hpp"
#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/exposure_segment.hpp"
#include "erfinv_stage/core/polynomial_segment.hpp"

using namespace erfinv_stage;

namespace {

CaptureRequest table_one(const std::string& profile, double gamma, double v_e) {
  CaptureRequest r;  // x0 0, xf 120, x_eps 60, t0 0 (Table I)
  r.profile.name = profile;
  r.profile.tau = 0.5;
  r.profile.gamma = gamma;
  r.profile.entry_speed = v_e;
  return r;
}

// Every invariant of an executable plan; returns a failure text or "".
::testing::AssertionResult check_plan(const CapturePlan& plan) {
  const CaptureRequest& r = plan.request;
  const auto& segs = plan.move.segments();
  const double x_tol = 1e-9 * (1 + std::fabs(r.xf)), v_tol = 1e-6 * (1 + plan.peak_speed);
  if (segs.empty()) return ::testing::AssertionFailure() << "no segments";
  auto first = segs.front()->state(segs.front()->t_begin());
  auto last = segs.back()->state(segs.back()->t_end());
  if (std::fabs(first.t - r.t0) > 1e-12) return ::testing::AssertionFailure() << "starts at " << first.t;
  if (std::fabs(first.x - r.x0) > x_tol) return ::testing::AssertionFailure() << "x(0) = " << first.x;
  if (std::fabs(last.x - r.xf) > x_tol) return ::testing::AssertionFailure() << "x(t_f) = " << last.x;
  if (plan.executable && (std::fabs(first.v) > v_tol || std::fabs(last.v) > v_tol))
    return ::testing::AssertionFailure() << "not at rest: v0 " << first.v << ", vf " << last.v;
  if (std::fabs(plan.t_final - last.t) > 1e-12) return ::testing::AssertionFailure() << "t_final";
  int windows = 0;
  const StageLimits& l = r.limits;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const auto& s = *segs[i];
    if (s.t_end() < s.t_begin()) return ::testing::AssertionFailure() << "segment " << i << " reversed in time";
    if (s.direction() < 0) return ::testing::AssertionFailure() << "segment " << i << " moves in -x";
    if (i > 0) {
      auto a = segs[i - 1]->state(segs[i - 1]->t_end()), b = s.state(s.t_begin());
      if (std::fabs(a.t - b.t) > 1e-12 || std::fabs(a.x - b.x) > x_tol ||
          (plan.executable && std::fabs(a.v - b.v) > v_tol))
        return ::testing::AssertionFailure()
               << "discontinuity at segment " << i << ": t " << a.t << "/" << b.t << " x " << a.x
               << "/" << b.x << " v " << a.v << "/" << b.v;
    }
    if (s.in_exposure()) {
      ++windows;
      auto in = s.state(s.t_begin()), out = s.state(s.t_end());
      const double g = plan.profile->gamma();
      if (std::fabs(in.x - (r.x_eps - g)) > x_tol || std::fabs(out.x - (r.x_eps + g)) > x_tol)
        return ::testing::AssertionFailure() << "window at " << in.x << " .. " << out.x;
      if (std::fabs(in.t - plan.exposure_start) > 1e-12 || std::fabs(out.t - plan.exposure_end) > 1e-12)
        return ::testing::AssertionFailure() << "window times";
    }
    // Limits: peaks are exact for polynomial segments and come from the profile in the window.
    if (plan.executable || s.in_exposure()) {
      if (l.v_max > 0 && s.peak_speed() > l.v_max * (1 + 1e-9))
        return ::testing::AssertionFailure() << "segment " << i << " speed " << s.peak_speed();
      if (l.a_max > 0 && s.peak_acceleration() > l.a_max * (1 + 1e-9))
        return ::testing::AssertionFailure() << "segment " << i << " accel " << s.peak_acceleration();
    }
    if (auto* p = dynamic_cast<const PolynomialSegment*>(&s))
      if (l.j_max > 0 && std::fabs(p->jerk()) > l.j_max * (1 + 1e-9))
        return ::testing::AssertionFailure() << "segment " << i << " jerk " << p->jerk();
    // time_at inverts the segment (the step schedule relies on it) wherever it moves.
    for (int k = 1; k < 8; ++k) {
      const double t = s.t_begin() + (s.t_end() - s.t_begin()) * k / 8;
      auto st = s.state(t);
      if (std::fabs(st.v) < 1e-2) continue;
      if (std::fabs(s.time_at(st.x) - t) > 1e-9)
        return ::testing::AssertionFailure() << "segment " << i << " time_at off by " << s.time_at(st.x) - t;
    }
  }
  if (windows != 1) return ::testing::AssertionFailure() << windows << " exposure segments";
  return ::testing::AssertionSuccess();
}

}  // namespace

// docs/MATH.md §14's reference t_f (Table I, constant v_e outside the window).
TEST(CapturePlanner, PaperTimingReproducesTableOne) {
  struct Row { double gamma, v_e, t_f; };
  for (Row row : {Row{3, 15, 8.1}, Row{3, 25, 5.06}, Row{3, 50, 2.78}, Row{3, 100, 1.64},
                  Row{2, 50, 2.82}, Row{5, 50, 2.70}}) {
    CaptureRequest r = table_one("erfinv", row.gamma, row.v_e);
    r.paper_timing = true;
    CapturePlan plan = plan_capture(r);
    EXPECT_NEAR(plan.t_final, row.t_f, 1e-12) << row.gamma << " " << row.v_e;
    const double theta = (120 - 2 * row.gamma) / 2 / row.v_e;
    EXPECT_NEAR(plan.t_center, theta + 0.25, 1e-12);
    EXPECT_NEAR(plan.exposure_start, theta, 1e-12);
    EXPECT_NEAR(plan.exposure_end, theta + 0.5, 1e-12);
    EXPECT_FALSE(plan.executable);
    EXPECT_TRUE(check_plan(plan));
    // Constant speed outside: the move's effort is the window's alone.
    EXPECT_NEAR(plan.control_effort_move, plan.control_effort, 1e-6 * plan.control_effort);
    EXPECT_NEAR(plan.move.state(plan.t_center).x, 60.0, 1e-9);
  }
  CapturePlan p50 = plan_capture([] { auto r = table_one("erfinv", 3, 50); r.paper_timing = true; return r; }());
  EXPECT_NEAR(p50.profile->delta(), 1.528256, 1e-6);
  EXPECT_NEAR(p50.entry_accel, -3211.21, 0.01);
  EXPECT_NEAR(p50.peak_speed, 50.0, 1e-6);
}

TEST(CapturePlanner, PaperTimingStillChecksTheWindow) {
  CaptureRequest r = table_one("erfinv", 3, 50);
  r.paper_timing = true;
  r.limits.a_max = 100;  // outside the window this would not matter, inside it does
  EXPECT_THROW(plan_capture(r), InvalidArgument);
  r.limits.a_max = 4000;
  r.limits.v_max = 40;  // the window enters at 50 mm/s
  EXPECT_THROW(plan_capture(r), InvalidArgument);
  r.limits.v_max = 60;
  EXPECT_NO_THROW(plan_capture(r));
}

// Without a_max the approach spreads a constant acceleration v_e^2/(2D) over the whole
// distance D, so each side takes 2D/v_e.
TEST(CapturePlanner, DefaultApproachUsesTheWholeDistance) {
  CapturePlan plan = plan_capture(table_one("erfinv", 3, 50));
  EXPECT_NEAR(plan.t_final, 0.5 + 4 * 57.0 / 50, 1e-9);
  EXPECT_NEAR(plan.exposure_start, 2 * 57.0 / 50, 1e-9);
  EXPECT_NEAR(plan.peak_accel, 3211.21, 0.01);  // the window's entry dominates
  EXPECT_TRUE(plan.executable);
  EXPECT_TRUE(check_plan(plan));
  // The approach's own acceleration: v^2 / (2D).
  EXPECT_NEAR(plan.move.segments().front()->peak_acceleration(), 50.0 * 50 / (2 * 57), 1e-9);
  // E of the move: window plus two constant-acceleration phases of 2D/v each.
  const double a = 2500.0 / 114, T = 114.0 / 50;
  EXPECT_NEAR(plan.control_effort_move,
              std::sqrt(plan.control_effort * plan.control_effort + 2 * a * a * T), 1e-4);
}

// With a_max: accelerate at a_max to v_e, cruise at v_e: each side takes D/v_e + v_e/(2 a_max).
TEST(CapturePlanner, TrapezoidalApproachWithAMax) {
  CaptureRequest r = table_one("erfinv", 3, 50);
  r.limits.a_max = 4000;
  r.limits.v_max = 80;
  CapturePlan plan = plan_capture(r);
  EXPECT_NEAR(plan.t_final, 0.5 + 2 * (57.0 / 50 + 50.0 / 8000), 1e-9);
  EXPECT_LE(plan.peak_accel, 4000);
  EXPECT_TRUE(check_plan(plan));
}

// With j_max: S-curve; a full speed change of duration T = v/a + a/j covers v T / 2.
TEST(CapturePlanner, SCurveApproachWithJMax) {
  CaptureRequest r = table_one("linear", 3, 50);  // entry speed 12 mm/s, gentle window
  r.limits.a_max = 100;
  r.limits.j_max = 1000;
  CapturePlan plan = plan_capture(r);
  const double v = 12, T = v / 100 + 100.0 / 1000;
  EXPECT_NEAR(plan.t_final, 0.5 + 2 * (57.0 / v + T / 2), 1e-9);
  EXPECT_TRUE(check_plan(plan));
  EXPECT_EQ(plan.move.segments().size(), 9u);  // 3 + cruise, window, cruise + 3
  // Triangular acceleration when v_e < a^2/j.
  r.limits.a_max = 1000;
  plan = plan_capture(r);
  EXPECT_NEAR(plan.t_final, 0.5 + 2 * (57.0 / v + std::sqrt(v / 1000)), 1e-9);
  EXPECT_LE(plan.peak_accel, std::sqrt(v * 1000) * (1 + 1e-12));
  EXPECT_TRUE(check_plan(plan));
  // j_max alone: the S-curve spreads over the whole distance when the jerk allows it.
  r.limits.a_max = 0;
  plan = plan_capture(r);
  EXPECT_NEAR(plan.exposure_start, 2 * 57.0 / v, 1e-9);
  EXPECT_TRUE(check_plan(plan));
}

TEST(CapturePlanner, EveryProfileGivesAContinuousMoveWithinLimits) {
  for (const std::string& name : profile_names()) {
    if (name == "table" || name == "optimal") continue;  // need samples
    for (double v_e : {25.0, 50.0, 100.0}) {
      for (int limits = 0; limits < 4; ++limits) {
        CaptureRequest r = table_one(name, 3, v_e);
        if (limits >= 1) r.limits.a_max = 1e5;
        if (limits >= 2) r.limits.j_max = 1e7;
        if (limits == 3) { r.limits.a_max = 0; r.limits.j_max = 1e6; }
        r.limits.v_max = 200;
        r.limits.travel_min = -10;
        r.limits.travel_max = 130;
        CapturePlan plan;
        try {
          plan = plan_capture(r);
        } catch (const InvalidArgument& e) {
          ADD_FAILURE() << name << " v_e " << v_e << " limits " << limits << ": " << e.what();
          continue;
        }
        EXPECT_TRUE(check_plan(plan)) << name << " v_e " << v_e << " limits " << limits;
        // Dense samples: positions never decrease, speeds within v_max.
        auto samples = plan.move.sample(1e-3);
        for (std::size_t k = 1; k < samples.size(); ++k) {
          ASSERT_GE(samples[k].x, samples[k - 1].x - 1e-9) << name << " at t " << samples[k].t;
          ASSERT_LE(std::fabs(samples[k].v), 200 * (1 + 1e-9));
        }
        EXPECT_GE(plan.control_effort_move, plan.control_effort * (1 - 1e-6)) << name;
      }
    }
  }
}

TEST(CapturePlanner, BadInputNamesParameterValueAndBound) {
  auto expect_error = [](CaptureRequest r, const std::string& parameter, const std::string& text) {
    try {
      plan_capture(r);
      ADD_FAILURE() << "no error for " << parameter;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.parameter(), parameter) << e.what();
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  CaptureRequest r = table_one("erfinv", 3, 50);
  { auto b = r; b.x0 = NAN; expect_error(b, "x0", "finite"); }
  { auto b = r; b.xf = INFINITY; expect_error(b, "xf", "finite"); }
  { auto b = r; b.x_eps = NAN; expect_error(b, "x_eps", "finite"); }
  { auto b = r; b.t0 = -1; expect_error(b, "t0", "within [0, 1000000]"); }
  // issue 13: t0 = 1e300 was "feasible" (and took ROS stamps out of range downstream).
  { auto b = r; b.t0 = 1e300; expect_error(b, "t0", "within [0, 1000000]"); }
  // issue 13: delta = 1e300 planned with E = -nan.
  { auto b = r; b.profile.entry_speed = 0; b.profile.delta = 1e300; expect_error(b, "delta", "linear profile"); }
  { auto b = r; b.xf = -5; expect_error(b, "xf", "> x0"); }
  { auto b = r; b.x_eps = 2; expect_error(b, "x_eps", ">= x0"); }
  { auto b = r; b.x_eps = 118; expect_error(b, "x_eps", "<= xf"); }
  { auto b = r; b.limits.travel_max = 100; expect_error(b, "xf", "100"); }
  { auto b = r; b.limits.travel_min = 10; expect_error(b, "x0", "10"); }
  { auto b = r; b.limits.travel_min = 50; b.limits.travel_max = 40; expect_error(b, "travel_min", "travel_max"); }
  { auto b = r; b.limits.v_max = -1; expect_error(b, "v_max", ">= 0"); }
  { auto b = r; b.limits.a_max = NAN; expect_error(b, "a_max", "finite"); }
  { auto b = r; b.limits.j_max = -3; expect_error(b, "j_max", ">= 0"); }
  { auto b = r; b.limits.v_max = 40; expect_error(b, "entry_speed", "v_max = 40"); }
  // From make_profile: tau, gamma, NaN and the minimum entry speed 2 gamma / tau = 12 mm/s.
  { auto b = r; b.profile.tau = 0; EXPECT_THROW(plan_capture(b), InvalidArgument); }
  { auto b = r; b.profile.gamma = -1; EXPECT_THROW(plan_capture(b), InvalidArgument); }
  { auto b = r; b.profile.entry_speed = NAN; EXPECT_THROW(plan_capture(b), InvalidArgument); }
  { auto b = r; b.profile.entry_speed = 12; expect_error(b, "entry_speed", "12"); }
  { auto b = r; b.profile.name = "no_such_profile"; EXPECT_THROW(plan_capture(b), InvalidArgument); }
}

TEST(CapturePlanner, ApproachTooShortReportsLargestEntrySpeed) {
  CaptureRequest r = table_one("erfinv", 3, 25);  // window entry accel 431 mm/s^2
  r.x0 = 56.75;  // D = 0.25 mm
  r.limits.a_max = 1000;  // sqrt(2 * 1000 * 0.25) = 22.36 mm/s
  try {
    plan_capture(r);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.parameter(), "entry_speed");
    EXPECT_DOUBLE_EQ(e.value(), 25.0);
    EXPECT_NEAR(e.nearest_feasible(), std::sqrt(500.0), 1e-9);
    EXPECT_NE(std::string(e.what()).find("22.36"), std::string::npos) << e.what();
  }
  // The exit side is the tighter one here: sqrt(2 * 1000 * 0.2) = 20.
  r.xf = 63.2;
  try {
    plan_capture(r);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NEAR(e.nearest_feasible(), 20.0, 1e-9);
  }
  // Linear: its entry speed 2 gamma / tau follows from tau, so tau is named.
  r.profile.name = "linear";  // 12 mm/s
  r.limits.a_max = 1000;
  r.x0 = 56.95;  // approach 0.05 mm: sqrt(100) = 10 mm/s -> tau >= 6 / 10
  try {
    plan_capture(r);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.parameter(), "tau");
    EXPECT_NEAR(e.nearest_feasible(), 0.6, 1e-6);
    r.profile.tau = e.nearest_feasible();
    EXPECT_TRUE(check_plan(plan_capture(r)));
  }
  r = table_one("erfinv", 3, 50);
  // With the window starting at x0 there is no room to accelerate at all.
  r.xf = 120;
  r.x0 = 57;
  r.limits.a_max = 0;
  EXPECT_THROW(plan_capture(r), InvalidArgument);
  r.paper_timing = true;  // ...but the paper's instant start needs none
  EXPECT_NO_THROW(plan_capture(r));
  // j_max alone: the S-curve over D needs v^1.5/sqrt(j) <= D.
  r = table_one("erfinv", 3, 50);
  r.limits.j_max = 100;  // largest v = cbrt(100 * 57^2) = 68.7 > 50: fine
  EXPECT_NO_THROW(plan_capture(r));
  r.limits.j_max = 30;   // cbrt(30 * 57^2) = 46.6 < 50
  try {
    plan_capture(r);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NEAR(e.nearest_feasible(), std::cbrt(30 * 57.0 * 57), 1e-6);
  }
  // S-curve with both: the nearest value plans, a little more does not.
  r.limits.a_max = 500;
  r.limits.j_max = 2000;
  r.x0 = 50;  // D = 7 mm
  double best = 0;
  try {
    plan_capture(r);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    best = e.nearest_feasible();
  }
  ASSERT_GT(best, 12);
  r.profile.entry_speed = best * (1 - 1e-9);
  EXPECT_TRUE(check_plan(plan_capture(r)));
  r.profile.entry_speed = best * (1 + 1e-6);
  EXPECT_THROW(plan_capture(r), InvalidArgument);
}

// The erfinv entry acceleration -gamma v_e^2/delta^2 grows with v_e; the planner reports the
// largest v_e that fits a_max.
TEST(CapturePlanner, WindowAccelerationReportsLargestEntrySpeed) {
  CaptureRequest r = table_one("erfinv", 3, 50);  // entry accel 3211 mm/s^2
  r.limits.a_max = 1000;
  double best = 0;
  try {
    plan_capture(r);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.parameter(), "entry_speed");
    EXPECT_NE(std::string(e.what()).find("a_max = 1000"), std::string::npos) << e.what();
    best = e.nearest_feasible();
  }
  // Between 25 (431 mm/s^2) and 50 (3211 mm/s^2).
  ASSERT_GT(best, 25);
  ASSERT_LT(best, 50);
  r.profile.entry_speed = best;
  CapturePlan plan = plan_capture(r);
  EXPECT_NEAR(plan.peak_accel_window, 1000, 1e-6);
  EXPECT_TRUE(check_plan(plan));
  r.profile.entry_speed = best * (1 + 1e-6);
  EXPECT_THROW(plan_capture(r), InvalidArgument);
  // A fixed-shape profile (parabolic: 8 gamma / tau^2 = 96 mm/s^2) reports the smallest tau.
  r = table_one("parabolic", 3, 50);
  r.limits.a_max = 50;
  try {
    plan_capture(r);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.parameter(), "tau");
    EXPECT_NEAR(e.nearest_feasible(), 0.5 * std::sqrt(96.0 / 50), 1e-6);
  }
}

// The error a plan throws (an empty one, and a test failure, when it throws none).
InvalidArgument plan_error(const CaptureRequest& r) {
  try {
    plan_capture(r);
  } catch (const InvalidArgument& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return InvalidArgument("", 0.0, "");
}

// v_min: the window's minimum speed must reach it; the error names the nearest feasible knob.
TEST(CapturePlanner, MinimumSpeedReportsTheNearestFeasibleValue) {
  // erfinv's minimum speed 1/A rises as v_e falls (7.28 mm/s at 50, 8.88 at 25).
  CaptureRequest r = table_one("erfinv", 3, 50);
  r.limits.v_min = 8;
  double best = 0;
  {
    const InvalidArgument e = plan_error(r);
    EXPECT_EQ(e.parameter(), "entry_speed");
    EXPECT_NE(std::string(e.what()).find("below v_min = 8 mm/s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("largest feasible entry_speed"), std::string::npos);
    best = e.nearest_feasible();
  }
  ASSERT_GT(best, 25);
  ASSERT_LT(best, 50);
  r.profile.entry_speed = best;
  CapturePlan plan = plan_capture(r);
  EXPECT_NEAR(plan.profile->min_speed(), 8, 1e-6);
  EXPECT_TRUE(check_plan(plan));
  // Above 2 gamma / tau = 12 mm/s no erfinv fits (its minimum is below the linear speed).
  r.limits.v_min = 20;
  {
    const InvalidArgument e = plan_error(r);
    EXPECT_NE(std::string(e.what()).find("no value of entry_speed fits"), std::string::npos)
        << e.what();
    EXPECT_TRUE(std::isnan(e.nearest_feasible()));
  }
  // linear (12 mm/s) reports the largest tau: 2 gamma / tau >= 20 -> tau <= 0.3 s.
  r = table_one("linear", 3, 50);
  r.limits.v_min = 20;
  {
    const InvalidArgument e = plan_error(r);
    EXPECT_EQ(e.parameter(), "tau");
    EXPECT_NEAR(e.nearest_feasible(), 0.3, 1e-9);
    EXPECT_NE(std::string(e.what()).find("largest feasible tau"), std::string::npos) << e.what();
  }
  // dwell and parabolic stop at x_eps: nothing fits any v_min > 0.
  for (const char* name : {"dwell", "parabolic"}) {
    r = table_one(name, 3, 50);
    r.limits.v_min = 1;
    EXPECT_THROW(plan_capture(r), InvalidArgument) << name;
  }
  // v_min at the profile's minimum plans; default 0 is no limit.
  r = table_one("linear", 3, 50);
  r.limits.v_min = 12;
  EXPECT_TRUE(check_plan(plan_capture(r)));
  // Bad values.
  r.limits.v_min = -1;
  EXPECT_THROW(plan_capture(r), InvalidArgument);
  r.limits.v_min = NAN;
  EXPECT_THROW(plan_capture(r), InvalidArgument);
  r.limits.v_min = 30;
  r.limits.v_max = 20;
  {
    const InvalidArgument e = plan_error(r);
    EXPECT_EQ(e.parameter(), "v_min");
    EXPECT_NE(std::string(e.what()).find("must be <= v_max = 20"), std::string::npos) << e.what();
  }
}

// Random requests: each one either plans a move that meets every invariant or is refused with
// a named bound; refusals that offer a nearest feasible entry speed plan with that value.
TEST(CapturePlanner, PropertyRandomRequests) {
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> U(0, 1);
  const std::vector<std::string> names = {"erfinv", "linear", "parabolic", "dwell", "gaussian",
                                          "uniform", "parabolic_rtd"};
  int planned = 0, refused = 0, recovered = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    CaptureRequest r;
    r.profile.name = names[trial % names.size()];
    r.profile.tau = 0.05 + 1.5 * U(rng);
    r.profile.gamma = 0.2 + 8 * U(rng);
    r.profile.entry_speed = 2 * r.profile.gamma / r.profile.tau * (1.02 + 10 * U(rng));
    r.x0 = -50 + 100 * U(rng);
    r.x_eps = r.x0 + r.profile.gamma + 100 * U(rng);
    r.xf = r.x_eps + r.profile.gamma + 100 * U(rng);
    r.t0 = 10 * U(rng);
    r.paper_timing = U(rng) < 0.1;
    if (U(rng) < 0.6) r.limits.a_max = std::pow(10.0, 1 + 4 * U(rng));
    if (U(rng) < 0.4) r.limits.j_max = std::pow(10.0, 2 + 5 * U(rng));
    if (U(rng) < 0.5) r.limits.v_max = 10 + 500 * U(rng);
    try {
      CapturePlan plan = plan_capture(r);
      ASSERT_TRUE(check_plan(plan)) << "trial " << trial << " " << r.profile.name;
      ++planned;
    } catch (const InvalidArgument& e) {
      ++refused;
      ASSERT_FALSE(e.parameter().empty());
      ASSERT_NE(std::string(e.what()).find("is invalid"), std::string::npos);
      if ((e.parameter() == "entry_speed" || e.parameter() == "tau") &&
          std::isfinite(e.nearest_feasible())) {
        CaptureRequest fixed = r;
        (e.parameter() == "tau" ? fixed.profile.tau : fixed.profile.entry_speed) = e.nearest_feasible();
        try {
          ASSERT_TRUE(check_plan(plan_capture(fixed))) << "trial " << trial;
          ++recovered;
        } catch (const InvalidArgument& e2) {
          // Another bound (e.g. the minimum 2 gamma / tau, or v_max) may still apply; it must
          // then name a different bound than the one that was fixed.
          ASSERT_NE(std::string(e2.what()), std::string(e.what())) << "trial " << trial;
        }
      }
    }
  }
  EXPECT_GT(planned, 1000);
  EXPECT_GT(refused, 100);
  EXPECT_GT(recovered, 50);
}

// Fuzz finding (fuzz_plan_request): huge values reached Boost's toms748 with an infinite
// bracket and escaped as std::domain_error. Every refusal must be the project's InvalidArgument.
TEST(CapturePlanner, HugeValuesAreRefusedAsInvalidArgument) {
  for (const char* profile : {"erfinv", "gaussian"}) {
    CaptureRequest r = table_one(profile, 1e300, 1e300);
    r.profile.tau = 1e10;  // v_e tau = 1e310 overflows
    EXPECT_THROW(plan_capture(r), InvalidArgument) << profile;
    r.profile.tau = 1;
    r.profile.gamma = 1;  // v_e = 5e299 x 2 gamma / tau: beyond the steepest Gaussian
    try {
      plan_capture(r);
      ADD_FAILURE() << profile << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.parameter(), "entry_speed") << e.what();
    }
  }
}

// The S-curve's largest speed with j_max so large that j D^2 overflows: the a_max bound
// sqrt(2 a D) brackets it (before, the bracket's upper end was inf).
TEST(CapturePlanner, LargestSpeedWithHugeJerkIsTheAccelerationBound) {
  ApproachLimits lim;
  lim.a_max = 1e4;
  lim.j_max = 1e306;
  const double v = largest_speed_for_distance(100, lim);
  EXPECT_NEAR(v, std::sqrt(2 * 1e4 * 100), 1e-6 * v);
  lim.a_max = 1e306;
  lim.j_max = 1e306;
  EXPECT_THROW(largest_speed_for_distance(1e10, lim), InvalidArgument);
}
