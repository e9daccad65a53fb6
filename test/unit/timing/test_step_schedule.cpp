#include <gtest/gtest.h>

#include <boost/math/special_functions/erf.hpp>
#include <cmath>
#include <sstream>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/exposure_segment.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/timing/step_schedule.hpp"
#include "erfinv_stage/timing/step_times_csv.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;

namespace {

// docs/MATH.md §4.4: t(x) = t_c + A delta sqrt(pi/2) erf(y / (sqrt2 delta)), spelled out here.
double closed_form_time(double t_c, double x_eps, double A, double delta, double x) {
  return t_c + A * delta * std::sqrt(M_PI / 2) * boost::math::erf((x - x_eps) / (std::sqrt(2.0) * delta));
}

}  // namespace

TEST(StepSchedule, ErfinvWindowMatchesClosedForm) {
  ProfileSpec spec;
  spec.name = "erfinv";
  spec.tau = 0.5;
  spec.gamma = 3;
  spec.entry_speed = 50;
  std::shared_ptr<const ExposureProfile> p = make_profile(spec);
  const double t_c = 1.25, x_eps = 10.0;
  Trajectory window({std::make_shared<ExposureSegment>(p, t_c, x_eps)});
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = build_step_schedule(window, d, x_eps - 3.0, 0);
  ASSERT_EQ(s.size(), static_cast<std::size_t>(std::llround(6.0 * d.steps_per_mm)));
  EXPECT_EQ(s.numeric_fallbacks, 0u);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double x = s.position_after(k);
    EXPECT_NEAR(s.t[k], closed_form_time(t_c, x_eps, p->amplitude(), p->delta(), x), 1e-12) << k;
    EXPECT_EQ(s.dir[k], 1);
  }
  // docs/MATH.md §14: gamma 3, v_e 50 -> delta 1.528256, A 0.137340; the last step is the
  // window's exit, exactly tau/2 after the centre.
  EXPECT_NEAR(p->delta(), 1.528256, 1e-6);
  EXPECT_NEAR(s.t.back(), t_c + 0.25, 1e-12);
}

// The RTD of the schedule itself: the time between consecutive steps is the residence time of
// that step's cell, which must equal the planned RTD integrated over the cell.
TEST(StepSchedule, ScheduleRtdMatchesPlannedRtd) {
  ProfileSpec spec;
  spec.name = "erfinv";
  spec.tau = 0.5;
  spec.gamma = 3;
  spec.entry_speed = 50;
  std::shared_ptr<const ExposureProfile> p = make_profile(spec);
  Trajectory window({std::make_shared<ExposureSegment>(p, 0.25, 0.0)});
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = build_step_schedule(window, d, -3.0, 0);
  const double h = d.step_mm();
  double total = 0;
  for (std::size_t k = 1; k < s.size(); ++k) {
    const double y0 = s.position_after(k - 1), y1 = s.position_after(k);
    const double dwell = s.t[k] - s.t[k - 1];
    const double planned = p->residence_cdf(y1) - p->residence_cdf(y0);
    EXPECT_NEAR(dwell, planned, 1e-11) << k;
    // And the density: tau_r(y) = 1/xdot at the cell centre, to O(h^2).
    EXPECT_NEAR(dwell / h, p->residence_density(0.5 * (y0 + y1)), 1e-6 * p->residence_density(0.0));
    total += dwell;
  }
  EXPECT_NEAR(total + (s.t[0] - 0.0), spec.tau, 1e-12);  // the window lasts tau
}

TEST(StepSchedule, WholePlanStepsAreCertifiedAndTriggered) {
  const CapturePlan plan = plan_capture(test::short_capture());
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = build_step_schedule(plan, d);
  ASSERT_EQ(s.size(), static_cast<std::size_t>(std::llround(20.0 * d.steps_per_mm)));
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double x = s.position_after(k);
    const TrajectoryState st = plan.move.state(s.t[k]);
    // Within 10 ns: the position error is at most |v| * 10 ns (+ rounding).
    EXPECT_LE(std::fabs(st.x - x), std::fabs(st.v) * 10e-9 + 1e-9) << k;
    if (k > 0) {
      EXPECT_GT(s.t[k], s.t[k - 1]);
    }
  }
  EXPECT_NEAR(s.position_end(), 20.0, 1e-12);
  EXPECT_TRUE(s.has_trigger);
  EXPECT_DOUBLE_EQ(s.trigger_rise, plan.exposure_start);
  EXPECT_DOUBLE_EQ(s.trigger_fall, plan.exposure_end);
  TriggerConfig edge;
  edge.mode = TriggerConfig::Mode::kEdge;
  edge.pulse_width = 2e-4;
  const StepSchedule e = build_step_schedule(plan, d, edge);
  EXPECT_DOUBLE_EQ(e.trigger_fall, plan.exposure_start + 2e-4);
}

TEST(StepSchedule, PulseTrainFramesLieOutsideTheExposureAndAreChecked) {
  const CapturePlan plan = plan_capture(test::short_capture());
  const DriveConfig d = test::fast_drive();
  TriggerConfig t;
  t.pre_frames = 3;
  t.post_frames = 2;
  t.frame_period = 0.01;
  t.frame_width = 0.002;
  t.min_frame_period = 0.005;
  const StepSchedule s = build_step_schedule(plan, d, t);
  ASSERT_EQ(s.frame_rise.size(), 5u);
  EXPECT_NEAR(s.frame_rise[0], plan.exposure_start - 0.03, 1e-12);
  EXPECT_NEAR(s.frame_rise[2], plan.exposure_start - 0.01, 1e-12);
  EXPECT_NEAR(s.frame_rise[3] + t.frame_width, plan.exposure_end + 0.01, 1e-12);
  for (const double r : s.frame_rise)
    EXPECT_TRUE(r + t.frame_width <= s.trigger_rise || r >= s.trigger_fall) << "a frame inside the exposure";
  int frame_edges = 0;
  for (const LineEdge& e : s.edges())
    if (e.line == DriveLine::kTrigger && e.step == kFramePulseStep) ++frame_edges;
  EXPECT_EQ(frame_edges, 10);
  // Faster than the camera can take frames, a frame as long as its period, or pulses outside
  // the move: refused, naming the setting.
  TriggerConfig fast = t;
  fast.frame_period = 0.004;
  EXPECT_THROW(build_step_schedule(plan, d, fast), InvalidArgument);
  TriggerConfig wide = t;
  wide.frame_width = 0.01;
  EXPECT_THROW(build_step_schedule(plan, d, wide), InvalidArgument);
  TriggerConfig many = t;
  many.pre_frames = 1000;
  try {
    build_step_schedule(plan, d, many);
    ADD_FAILURE() << "1000 pre frames fit before the move";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("pre_frames"), std::string::npos) << e.what();
  }
}

TEST(StepSchedule, ReversalPlacesDirChangeAndCountsDown) {
  DriveConfig d = test::fast_drive();
  d.direction_polarity = -1;
  auto segs = test::trapezoid(0.0, 0.0, 2.0, 20.0, 2000.0);
  auto back = test::trapezoid(segs.back()->t_end(), 2.0, -1.5, 20.0, 2000.0);
  segs.insert(segs.end(), back.begin(), back.end());
  const StepSchedule s = build_step_schedule(Trajectory(segs), d, 0.0, 0);
  ASSERT_EQ(s.size(), static_cast<std::size_t>(std::llround(3.5 * d.steps_per_mm)));
  ASSERT_EQ(s.dir_changes.size(), 1u);
  const DirChange& c = s.dir_changes[0];
  EXPECT_EQ(c.dir, -1);
  EXPECT_EQ(c.before_step, static_cast<std::size_t>(std::llround(2.0 * d.steps_per_mm)));
  EXPECT_GE(c.t - s.t[c.before_step - 1], d.dir_hold);
  EXPECT_GE(s.t[c.before_step] - c.t, d.dir_setup);
  EXPECT_NEAR(s.position_end(), 0.5, 1e-12);
  // Polarity -1: moving +x shows DIR inactive.
  EXPECT_FALSE(s.dir_level(+1));
  EXPECT_TRUE(s.dir_level(-1));
  // Edges are in time order, DIR precedes the step it belongs to.
  const auto edges = s.edges();
  for (std::size_t i = 1; i < edges.size(); ++i) EXPECT_LE(edges[i - 1].t, edges[i].t);
}

TEST(StepSchedule, StartOffTheStepGridIsRejected) {
  const DriveConfig d = test::fast_drive();
  Trajectory move(test::trapezoid(0.0, 0.3, 1.0, 20.0, 2000.0));
  EXPECT_THROW(build_step_schedule(move, d, 0.0, 0), InvalidArgument);
  EXPECT_NO_THROW(build_step_schedule(move, d, 0.0, std::llround(0.3 * d.steps_per_mm)));
}

TEST(StepSchedule, CsvHasOneRowPerStep) {
  const DriveConfig d = test::fast_drive();
  Trajectory move(test::trapezoid(2.0, 0.0, 0.01, 5.0, 1000.0));
  const StepSchedule s = build_step_schedule(move, d, 0.0, 0);
  std::ostringstream os;
  write_step_times_csv(os, s, 2.0);
  std::istringstream is(os.str());
  std::string line;
  std::getline(is, line);
  EXPECT_EQ(line, "index,t_s,x_mm,dir");
  std::size_t rows = 0;
  while (std::getline(is, line)) {
    std::size_t idx;
    double t, x;
    int dir;
    ASSERT_EQ(std::sscanf(line.c_str(), "%zu,%lf,%lf,%d", &idx, &t, &x, &dir), 4);
    EXPECT_EQ(idx, rows);
    EXPECT_NEAR(t, s.t[rows] - 2.0, 1e-11);
    EXPECT_NEAR(x, (rows + 1) * d.step_mm(), 1e-9);
    EXPECT_EQ(dir, 1);
    ++rows;
  }
  EXPECT_EQ(rows, s.size());
}
