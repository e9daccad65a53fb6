// The Capture Monitor's model on a real plan (Table I erfinv, short move): curves on plan time,
// executed - planned in um, the window and the trigger edges (ExposureEvent on the capture's
// clock mapping, else the executed trajectory's own), lateness legends, PSF profiles with their
// L1 distances and the used one, the report's row; one capture at a time by trajectory id.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <sstream>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/core/psf_distance.hpp"
#include "erfinv_stage/monitor/capture_monitor.hpp"
#include "../timing/timing_test_util.hpp"

using namespace erfinv_stage;
using Kind = CaptureMonitor::Kind;

namespace {

// The timing tests' short capture: 0 .. 20 mm, window at 10 mm, v_e 50 mm/s.
CapturePlan short_plan() { return plan_capture(test::short_capture()); }

std::vector<TrajectoryState> sampled(const CapturePlan& plan, double dt, double shift_mm = 0) {
  std::vector<TrajectoryState> s;
  for (double t = plan.move.t_begin(); t <= plan.move.t_end() + 1e-12; t += dt) {
    TrajectoryState st = plan.move.state(t);
    st.t = t;
    st.x += shift_mm;
    s.push_back(st);
  }
  return s;
}

MonitorTrajectory trajectory(const std::string& id, const CapturePlan& plan, double dt,
                             double shift_mm = 0, double t_zero = NAN) {
  MonitorTrajectory t;
  t.id = id;
  t.samples = sampled(plan, dt, shift_mm);
  t.exposure_start = plan.exposure_start;
  t.exposure_end = plan.exposure_end;
  t.t_zero = t_zero;
  return t;
}

MonitorPsf psf(const std::string& id, const CapturePlan& plan, PsfSource source, double px_per_mm) {
  MonitorPsf p;
  p.id = id;
  p.psf = psf_from_profile(*plan.profile, px_per_mm, 0.0, source);
  return p;
}

}  // namespace

TEST(CaptureMonitor, CurvesErrorWindowAndTriggerEdges) {
  const CapturePlan plan = short_plan();
  CaptureMonitor m;
  EXPECT_TRUE(m.plots().capture_id.empty());
  // The plan: coarse samples and its exact move (executed - planned is taken against the move:
  // a cubic Hermite through 10 ms samples is tens of um off where the pieces join).
  MonitorTrajectory planned = trajectory("c1", plan, 0.01);
  planned.exact = std::make_shared<const Trajectory>(plan.move);
  ASSERT_TRUE(m.set_trajectory(Kind::kPlanned, planned));
  // Executed: 3 um ahead, dense, stamped; its own exposure window = the trigger edges.
  MonitorTrajectory ex = trajectory("c1", plan, 0.001, 0.003, 1000.0);
  ex.exposure_start = plan.exposure_start + 0.0004;
  ex.exposure_end = plan.exposure_end + 0.0004;
  ASSERT_TRUE(m.set_trajectory(Kind::kExecuted, ex));
  const MonitorPlots p = m.plots();
  EXPECT_EQ(p.capture_id, "c1");
  EXPECT_EQ(p.position.planned.x.size(), sampled(plan, 0.01).size());
  EXPECT_EQ(p.position.executed.x.size(), ex.samples.size());
  EXPECT_TRUE(p.position.measured.empty());
  ASSERT_FALSE(p.position.error_um.empty());
  for (double e : p.position.error_um.y) EXPECT_NEAR(e, 3.0, 1e-6);
  EXPECT_DOUBLE_EQ(p.position.window.begin, plan.exposure_start);
  EXPECT_DOUBLE_EQ(p.position.window.end, plan.exposure_end);
  EXPECT_DOUBLE_EQ(p.speed.window.end, plan.exposure_end);
  // No ExposureEvent yet: the executed trajectory's edges.
  ASSERT_EQ(p.position.trigger_edges.size(), 2u);
  EXPECT_DOUBLE_EQ(p.position.trigger_edges[0], plan.exposure_start + 0.0004);
  // The ExposureEvent on t_zero wins.
  ASSERT_TRUE(m.set_exposure({"c1", 1000.0 + plan.exposure_start + 0.001, 1000.0 + plan.exposure_end + 0.001}));
  const MonitorPlots q = m.plots();
  EXPECT_NEAR(q.position.trigger_edges[0], plan.exposure_start + 0.001, 1e-9);
  EXPECT_NEAR(q.position.trigger_edges[1], plan.exposure_end + 0.001, 1e-9);
  EXPECT_NEAR(q.t_range.begin, plan.move.t_begin(), 1e-9);
  EXPECT_NEAR(q.t_range.end, plan.move.t_end(), 1e-3);
  // Speed: the plan's v.
  EXPECT_NEAR(q.speed.planned.y[10], plan.move.state(q.speed.planned.x[10]).v, 1e-9);
}

TEST(CaptureMonitor, OneCaptureAtATime) {
  const CapturePlan plan = short_plan();
  CaptureMonitor m;
  ASSERT_TRUE(m.set_trajectory(Kind::kPlanned, trajectory("c1", plan, 0.01)));
  ASSERT_TRUE(m.set_psf(psf("c1", plan, PsfSource::Expected, 20)));
  const auto r1 = m.revision();
  ASSERT_TRUE(m.set_trajectory(Kind::kPlanned, trajectory("c2", plan, 0.01)));
  EXPECT_GT(m.revision(), r1);
  EXPECT_EQ(m.capture_id(), "c2");
  EXPECT_TRUE(m.plots().psf.curves.empty()) << "c1's PSF went with c1";
  // A late message of c1 is ignored and changes nothing.
  const auto r2 = m.revision();
  EXPECT_FALSE(m.set_psf(psf("c1", plan, PsfSource::Measured, 20)));
  EXPECT_EQ(m.revision(), r2);
  EXPECT_EQ(m.capture_id(), "c2");
}

TEST(CaptureMonitor, BadInputsAreRefusedAndTakeNothing) {
  const CapturePlan plan = short_plan();
  CaptureMonitor m;
  MonitorTrajectory t = trajectory("c1", plan, 0.01);
  std::swap(t.samples[3], t.samples[4]);
  EXPECT_THROW(m.set_trajectory(Kind::kPlanned, t), InvalidArgument);
  MonitorPsf even = psf("c1", plan, PsfSource::Measured, 20);
  even.psf.kernel = cv::Mat::ones(1, 4, CV_32F) / 4;
  EXPECT_THROW(m.set_psf(even), InvalidArgument);
  LatenessSeries l;
  l.t = {0.1, 0.2};
  l.lateness_us = {1};
  EXPECT_THROW(m.set_lateness("c1", l), InvalidArgument);
  EXPECT_TRUE(m.capture_id().empty());
  EXPECT_EQ(m.revision(), 0u);
}

TEST(CaptureMonitor, LatenessLegendsAndAbortBound) {
  CaptureMonitor m;
  LatenessSeries l;
  l.t = {0.1, 0.2, 0.3};
  l.lateness_us = {12, 3400, 7};
  l.stats.edges = 5000;
  l.stats.p50_us = 8.5;
  l.stats.p99_us = 41;
  l.stats.max_us = 3400;
  l.abort_lateness_us = 20000;
  ASSERT_TRUE(m.set_lateness("c1", l));
  const LatenessPlot p = m.plots().lateness;
  EXPECT_EQ(p.edges.y, l.lateness_us);
  EXPECT_EQ(p.legend, "5000 edges: p50 8.5, p99 41, max 3400 us");
  EXPECT_EQ(p.abort_legend, "abort bound 20000 us");
  EXPECT_DOUBLE_EQ(p.abort_us, 20000);
  l.abort_lateness_us = 0;
  ASSERT_TRUE(m.set_lateness("c1", l));
  EXPECT_TRUE(std::isnan(m.plots().lateness.abort_us));
  EXPECT_EQ(m.plots().lateness.abort_legend, "no abort bound");
}

TEST(CaptureMonitor, PsfsTheirDistancesAndTheOneUsed) {
  const CapturePlan plan = short_plan();
  CaptureMonitor m;
  const MonitorPsf planned = psf("c1", plan, PsfSource::Expected, 20);
  MonitorPsf measured = psf("c1", plan, PsfSource::Measured, 20);
  // A measured PSF a little off: the kernel shifted by one tap.
  cv::Mat k = measured.psf.kernel.clone();
  cv::Mat shifted = cv::Mat::zeros(k.size(), k.type());
  k.colRange(0, k.cols - 1).copyTo(shifted.colRange(1, k.cols));
  shifted /= cv::sum(shifted)[0];
  measured.psf.kernel = shifted;
  ASSERT_TRUE(m.set_psf(planned));
  ASSERT_TRUE(m.set_psf(measured));
  MonitorPlots p = m.plots();
  ASSERT_EQ(p.psf.curves.size(), 2u);
  EXPECT_EQ(p.psf.curves[0].source, PsfSource::Expected);
  EXPECT_EQ(p.psf.curves[0].legend, "planned");
  const double l1 = psf_l1_distance(planned.psf.kernel, shifted);
  EXPECT_GT(l1, 0.01);
  std::ostringstream want;
  want.precision(3);
  want << "measured, L1 " << l1 << " to planned";
  EXPECT_EQ(p.psf.curves[1].legend, want.str());
  EXPECT_FALSE(p.psf.curves[0].used || p.psf.curves[1].used) << "no report yet";
  // The profile along the motion sums to 1, centred on offset 0.
  double sum = 0;
  for (double v : p.psf.curves[0].profile.y) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-5);
  EXPECT_EQ(p.psf.curves[0].profile.x.front(), -p.psf.curves[0].profile.x.back());

  MonitorReport r;
  r.id = "c1";
  r.success = true;
  r.profile = "erfinv";
  r.t_final = plan.t_final;
  r.control_effort = plan.control_effort;
  r.mse_blurred = 0.0123;
  r.mse_restored_expected = 0.00456;
  r.mse_restored_refined = 0.00321;
  r.psf_sources = {"expected", "measured"};
  ASSERT_TRUE(m.set_report(r));
  p = m.plots();
  EXPECT_TRUE(p.psf.curves[1].used);
  EXPECT_EQ(p.psf.curves[1].legend.rfind("measured (used), L1 ", 0), 0u) << p.psf.curves[1].legend;
  ASSERT_TRUE(p.report.present);
  ASSERT_EQ(p.report.fields.size(), 6u);
  EXPECT_EQ(p.report.fields[0], (std::pair<std::string, std::string>{"profile", "erfinv"}));
  EXPECT_EQ(p.report.fields[3].second, "0.0123");
  EXPECT_EQ(p.report.fields[4].second, "0.00321 (refined)");
  EXPECT_EQ(p.report.fields[5].second, "measured [expected + measured]");

  // A fallback PSF is a note, not a curve, and leaves the planned one alone.
  MonitorPsf fallback = psf("c1", plan, PsfSource::Expected, 20);
  fallback.fallback = true;
  fallback.fallback_reason = "too few frames";
  ASSERT_TRUE(m.set_psf(fallback));
  EXPECT_EQ(m.plots().psf.note, "measured: not used, planned kept (too few frames)");
  EXPECT_EQ(m.plots().psf.curves.size(), 2u);
  fallback.psf.source = PsfSource::Executed;  // the stage driver's PSF, confirmed by the fit
  fallback.fallback_reason = "consistent with executed motion";
  ASSERT_TRUE(m.set_psf(fallback));
  EXPECT_EQ(m.plots().psf.note, "measured: not used, executed kept (consistent with executed motion)");
}

TEST(PsfUsed, FieldFirstThenTheSources) {
  MonitorReport r;
  EXPECT_FALSE(psf_used(r).has_value());
  r.psf_sources = {"expected"};
  EXPECT_EQ(psf_used(r), PsfSource::Expected);
  r.psf_sources = {"expected", "measured"};
  EXPECT_EQ(psf_used(r), PsfSource::Measured);
  r.psf_sources = {"expected", "fallback: tracking lost"};
  EXPECT_EQ(psf_used(r), PsfSource::Expected);
  r.psf_used = "executed";
  EXPECT_EQ(psf_used(r), PsfSource::Executed);
  r.psf_used = "something new";
  EXPECT_FALSE(psf_used(r).has_value());
}

TEST(CaptureMonitor, ExecutedPsfFromTheExecutedTrajectory) {
  const CapturePlan plan = short_plan();
  CaptureMonitor m;
  ASSERT_TRUE(m.set_psf(psf("c1", plan, PsfSource::Expected, 20)));
  // Flown as planned (dense samples): the executed PSF is the planned one, within sampling.
  MonitorTrajectory ex = trajectory("c1", plan, 0.0002);
  ex.x_eps = 10;
  ASSERT_TRUE(m.set_trajectory(Kind::kExecuted, ex));
  MonitorPlots p = m.plots();
  ASSERT_EQ(p.psf.curves.size(), 2u);
  EXPECT_EQ(p.psf.curves[1].source, PsfSource::Executed);
  EXPECT_EQ(p.psf.curves[1].legend.rfind("executed (from x(t)), L1 ", 0), 0u) << p.psf.curves[1].legend;
  const Psf planned = psf_from_profile(*plan.profile, 20, 0.0);
  std::vector<double> t, x;
  for (const TrajectoryState& s : ex.samples) t.push_back(s.t), x.push_back(s.x);
  const Psf flown = psf_from_samples(t, x, plan.exposure_start, plan.exposure_end, 10, 20, 0.0);
  EXPECT_LT(psf_l1_distance(planned.kernel, flown.kernel), 0.02);
  double sum = 0;
  for (double v : p.psf.curves[1].profile.y) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-5);
  // Flown 0.2 mm (4 px) off: the executed PSF moves by 4 px, its L1 to the plan near 2.
  ex.samples = sampled(plan, 0.0002, 0.2);
  ASSERT_TRUE(m.set_trajectory(Kind::kExecuted, ex));
  p = m.plots();
  ASSERT_EQ(p.psf.curves.size(), 2u);
  const Curve& a = p.psf.curves[0].profile;
  const Curve& b = p.psf.curves[1].profile;
  const auto peak = [](const Curve& c) {
    return c.x[std::max_element(c.y.begin(), c.y.end()) - c.y.begin()];
  };
  EXPECT_NEAR(peak(b) - peak(a), 4.0, 1.0);
  // One that came on a topic wins over the computed one.
  ASSERT_TRUE(m.set_psf(psf("c1", plan, PsfSource::Executed, 20)));
  EXPECT_EQ(m.plots().psf.curves[1].legend.rfind("executed, L1 0 to planned", 0), 0u)
      << m.plots().psf.curves[1].legend;
  // No x_eps (an older message): no executed PSF, nothing thrown.
  CaptureMonitor n;
  ASSERT_TRUE(n.set_psf(psf("c2", plan, PsfSource::Expected, 20)));
  MonitorTrajectory bare = trajectory("c2", plan, 0.001);
  ASSERT_TRUE(n.set_trajectory(Kind::kExecuted, bare));
  EXPECT_EQ(n.plots().psf.curves.size(), 1u);
}
