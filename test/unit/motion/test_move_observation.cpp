// MoveObservation: which frames belong to a commanded move, when the estimate is due (early:
// all in mid-move; else move end, settle after the exposure or the camera's echo, max_wait), and what it gives (the measured PSF,
// the expected one as fallback, nothing without a plan or an exposure).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/finite_difference.hpp"
#include "erfinv_stage/core/sampled_segment.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/core/psf_distance.hpp"
#include "erfinv_stage/motion/move_observation.hpp"

#include "motion_faults.hpp"
#include "shifted_frames.hpp"

namespace erfinv_stage {
namespace {

constexpr double kPxPerMm = 8.0;

MoveObservationOptions options() {
  MoveObservationOptions o;
  o.geometry = ImageToStage{kPxPerMm, 180.0};
  o.settle_time = 0.3;
  o.max_wait = 2.0;
  return o;
}

CommandedMove lab_move(const std::string& profile = "erfinv") {
  CommandedMove m;
  m.plan = test::lab_plan();
  if (profile != m.plan->request.profile.name) {
    CaptureRequest r = m.plan->request;
    r.profile.name = profile;
    m.plan = plan_capture(r);
  }
  m.x_eps = m.plan->request.x_eps;
  return m;
}

// Frames of a stage moving as m.x(t) every 5 ms over the exposure +- 0.25 s, stamped on the
// plan's time base; wall time advances 1 ms a frame.
template <class Motion>
void feed_motion(MoveObservation& obs, const CapturePlan& plan, double& wall, const Motion& m) {
  const cv::Mat scene = test::load_scene("noise");
  const double t0 = plan.exposure_start - 0.25, t1 = plan.exposure_end + 0.25;
  const double x_ref = m.x(t0);
  for (double t : test::times(t0, t1, 1.0 / 200.0)) {
    const cv::Mat frame =
        test::shifted_frame(scene, 240, 180, 200, 200, -kPxPerMm * (m.x(t) - x_ref), 0.0);
    ASSERT_FALSE(frame.empty()) << "view left the scene at t = " << t;
    wall += 0.001;
    ASSERT_TRUE(obs.add_frame(t, frame, wall)) << "frame at " << t << " s taken as off the move";
  }
}

// The stage flying the plan exactly, late by `lag` (20 ms: a measurable fault).
void feed(MoveObservation& obs, const CapturePlan& plan, double& wall, double lag = 0.02) {
  test::FaultyMotion m(plan.move);
  m.lag = lag;
  feed_motion(obs, plan, wall, m);
}

TEST(MoveObservation, FramesOutsideTheMoveAreNotRecorded) {
  MoveObservation obs(lab_move(), options(), 0.0);
  const double latency = options().estimate.fit.max_latency;
  const cv::Mat frame(10, 10, CV_32F, cv::Scalar(0.5));
  EXPECT_FALSE(obs.add_frame(-latency - 0.01, frame, 0.1));
  EXPECT_FALSE(obs.add_frame(obs.move().t_final + latency + 0.01, frame, 0.1));
  EXPECT_TRUE(obs.add_frame(0.5, cv::Mat(), 0.1));  // unreadable: recorded, as lost
  EXPECT_EQ(obs.frames_off_move(), 2);
  ASSERT_EQ(obs.frames().size(), 1u);
  EXPECT_FALSE(obs.frames()[0].translation.ok);
}

TEST(MoveObservation, FrameTimeOffsetShiftsTheStamps) {
  MoveObservationOptions o = options();
  o.frame_time_offset = 0.01;
  MoveObservation obs(lab_move(), o, 0.0);
  obs.add_frame(0.5, cv::Mat(), 0.0);
  ASSERT_EQ(obs.frames().size(), 1u);
  EXPECT_DOUBLE_EQ(obs.frames()[0].t, 0.51);
}

TEST(MoveObservation, DueOnlyAfterTheMoveAndTheSettleTime) {
  const CommandedMove move = lab_move();
  const double tf = move.plan->t_final;
  MoveObservation obs(move, options(), 100.0);
  obs.set_exposure(move.plan->exposure_start, move.plan->exposure_end);
  obs.add_frame(move.plan->exposure_end + 0.01, cv::Mat(), 100.0);  // past the exposure end
  EXPECT_FALSE(obs.due(tf - 0.001, 200.0).now) << "due before the move ended";
  EXPECT_FALSE(obs.due(tf, 200.1).now) << "the quiet time counts from the move's end";
  EXPECT_FALSE(obs.due(tf, 200.35).now);
  const MoveObservation::Due due = obs.due(tf, 200.45);
  EXPECT_TRUE(due.now);
  EXPECT_EQ(due.problem, "");
}

// pulse_train: 12 frame pulses announced; the 7th frame (the first past the exposure) is
// followed by a pause longer than settle_time (seen under ASan: "7 tracked of 7 received").
TEST(MoveObservation, WithFramePulsesItWaitsForEveryPulsesFrame) {
  const CommandedMove move = lab_move();
  const double tf = move.plan->t_final, start = move.plan->exposure_start, end = move.plan->exposure_end;
  MoveObservation obs(move, options(), 0.0);
  obs.set_exposure(start, end, 12);
  double wall = 1.0;
  for (int k = 6; k >= 1; --k) obs.add_frame(start - 0.005 * k, cv::Mat(), wall += 0.001);
  obs.add_frame(end + 0.004, cv::Mat(), wall += 0.001);
  EXPECT_FALSE(obs.due(tf, wall).now);  // the move's end is seen now
  EXPECT_FALSE(obs.due(tf, wall + 0.5).now) << "due with 7 of the 12 pulses' frames";
  for (int k = 2; k <= 6; ++k) obs.add_frame(end + 0.005 * k - 0.001, cv::Mat(), wall += 0.6);
  EXPECT_FALSE(obs.due(tf, wall + 0.2).now) << "due within settle_time of the last frame";
  EXPECT_TRUE(obs.due(tf, wall + 0.31).now) << "all 12 came and settled";
  // Pulses whose frames never come: max_wait.
  MoveObservation lost(move, options(), 0.0);
  lost.set_exposure(start, end, 12);
  lost.add_frame(end + 0.004, cv::Mat(), 1.0);
  EXPECT_FALSE(lost.due(tf, 1.0).now);
  EXPECT_FALSE(lost.due(tf, 2.9).now);
  EXPECT_TRUE(lost.due(tf, 3.01).now) << "max_wait";
}

TEST(MoveObservation, WithoutAFramePastTheExposureItWaitsForTheEchoOrMaxWait) {
  const CommandedMove move = lab_move();
  const double tf = move.plan->t_final;
  {
    MoveObservation obs(move, options(), 0.0);
    obs.set_exposure(move.plan->exposure_start, move.plan->exposure_end);
    EXPECT_FALSE(obs.due(tf, 0.0).now);
    EXPECT_FALSE(obs.due(tf, 1.0).now) << "settled without a frame past the exposure or an echo";
    EXPECT_TRUE(obs.due(tf, 2.01).now) << "max_wait";
  }
  {
    MoveObservation obs(move, options(), 0.0);
    obs.set_exposure(move.plan->exposure_start, move.plan->exposure_end);
    EXPECT_FALSE(obs.due(tf, 0.0).now);
    obs.camera_done(0.5);  // the echo: all frames are out; quiet counts from it
    EXPECT_FALSE(obs.due(tf, 0.7).now);
    EXPECT_TRUE(obs.due(tf, 0.81).now);
  }
}

// The stage driver's exposed motion: the plan's samples up to `until` (plan time), as
// stage_driver/exposed_executed sends them mid-move.
std::vector<TrajectoryState> played_until(const CapturePlan& plan, double until) {
  std::vector<TrajectoryState> s;
  for (const TrajectoryState& p : plan.move.sample(0.001))
    if (p.t <= until) s.push_back(p);
  return s;
}

// Everything the estimate uses but the last piece: the exposure, the executed PSF, a model
// covering the window (exposure end + stream_margin 0.05 s) and the camera's echo.
struct EarlyInputs {
  bool exposure = true, psf = true, model = true, echo = true;
  double model_until = 0.06;  // s after the exposure end
};
MoveObservation early_observation(const CommandedMove& move, const EarlyInputs& in) {
  const CapturePlan& plan = *move.plan;
  MoveObservation obs(move, options(), 100.0);
  if (in.exposure) obs.set_exposure(plan.exposure_start, plan.exposure_end);
  if (in.psf) obs.set_executed_psf(psf_from_profile(*plan.profile, kPxPerMm, 180.0, PsfSource::Executed));
  if (in.model) {
    EXPECT_TRUE(obs.set_executed_motion(played_until(plan, plan.exposure_end + in.model_until), true));
  }
  obs.add_frame(plan.exposure_end + 0.04, cv::Mat(), 100.0);  // inside the window
  if (in.echo) obs.camera_done(100.0);
  return obs;
}

TEST(MoveObservation, EarlyDueOnceEverythingIsInWithoutTheMoveEndOrSettling) {
  const CommandedMove move = lab_move();
  const double mid = move.plan->exposure_end + 0.1;  // plan time: the move still runs
  ASSERT_LT(mid, move.plan->t_final - 0.5);
  MoveObservation all = early_observation(move, {});
  EXPECT_NEAR(all.model_end(), move.plan->exposure_end + 0.06, 0.001);  // its last sample
  // Frames sent before the echo may still be queued: 50 ms without one drain them.
  EXPECT_FALSE(all.due(mid, 100.04).now) << "the echo's frames may still be in the queue";
  const MoveObservation::Due due = all.due(mid, 100.06);  // not settle_time (0.3 s)
  EXPECT_TRUE(due.now) << "all is in: the estimate must not wait for the move's end";
  EXPECT_TRUE(due.early);
  EXPECT_EQ(due.problem, "");
  // Each input missing: not due before the move's end (the old rule then).
  for (int missing = 0; missing < 4; ++missing) {
    SCOPED_TRACE(missing);
    EarlyInputs in;
    (missing == 0 ? in.exposure : missing == 1 ? in.psf : missing == 2 ? in.model : in.echo) = false;
    MoveObservation obs = early_observation(move, in);
    EXPECT_FALSE(obs.due(mid, 100.06).now);
    EXPECT_FALSE(obs.due(mid, 150.0).now) << "never due before the move's end without it";
  }
  // A model ending inside the stream window does not cover it.
  EarlyInputs short_model;
  short_model.model_until = 0.04;
  MoveObservation obs = early_observation(move, short_model);
  EXPECT_FALSE(obs.due(mid, 100.06).now);
  // ... and then the old rule holds: the move's end and settle_time after the echo.
  const double tf = move.plan->t_final;
  EXPECT_FALSE(obs.due(tf, 100.2).now);
  const MoveObservation::Due late = obs.due(tf, 100.6);
  EXPECT_TRUE(late.now);
  EXPECT_FALSE(late.early);
}

TEST(MoveObservation, EarlyDueWithoutTheDrainOnceTheWindowsLastFrameOnTheGridIsIn) {
  const CommandedMove move = lab_move();
  const CapturePlan& plan = *move.plan;
  const double mid = plan.exposure_end + 0.1;
  const double window_end = plan.exposure_end + 0.05;
  // A 200 Hz stream whose grid's last frame in the window is 2 ms before its end.
  const auto stream_until = [&](double last) {
    MoveObservation obs = early_observation(move, {});  // echo at wall 100.0
    for (double t = window_end - 0.002 - 0.1; t <= last + 1e-9; t += 0.005) obs.add_frame(t, cv::Mat(), 100.0);
    return obs;
  };
  MoveObservation all = stream_until(window_end - 0.002);
  EXPECT_TRUE(all.due(mid, 100.001).now) << "the window's last frame is in: no drain to wait for";
  // The last frame still queued: the drain decides.
  MoveObservation queued = stream_until(window_end - 0.007);
  EXPECT_FALSE(queued.due(mid, 100.001).now) << "a frame of the window may still be queued";
  EXPECT_TRUE(queued.due(mid, 100.06).now);
  // Without the echo the camera may still send frames of the window: the grid alone is not enough.
  EarlyInputs no_echo;
  no_echo.echo = false;
  MoveObservation open = early_observation(move, no_echo);
  for (double t = window_end - 0.102; t <= window_end - 0.002 + 1e-9; t += 0.005) open.add_frame(t, cv::Mat(), 100.0);
  EXPECT_FALSE(open.due(mid, 100.06).now);
}

TEST(MoveObservation, EarlyDueOnAFramePastTheStreamWindowWithoutTheEcho) {
  const CommandedMove move = lab_move();
  const CapturePlan& plan = *move.plan;
  EarlyInputs in;
  in.echo = false;
  MoveObservation obs = early_observation(move, in);
  const double mid = plan.exposure_end + 0.1;
  obs.add_frame(plan.exposure_end + 0.049, cv::Mat(), 100.0);  // still inside the window
  EXPECT_FALSE(obs.due(mid, 100.0).now);
  obs.add_frame(plan.exposure_end + 0.051, cv::Mat(), 100.0);  // past it: the window is out
  const MoveObservation::Due due = obs.due(mid, 100.0);
  EXPECT_TRUE(due.now);
  EXPECT_TRUE(due.early);
  // pulse_train: its frames are the capture camera's pulses over the move; no early rule.
  MoveObservationOptions o = options();
  o.early_estimate = false;
  MoveObservation pulses(move, o, 100.0);
  pulses.set_exposure(plan.exposure_start, plan.exposure_end);
  pulses.set_executed_psf(psf_from_profile(*plan.profile, kPxPerMm, 180.0, PsfSource::Executed));
  ASSERT_TRUE(pulses.set_executed_motion(plan.move.sample(0.001)));
  pulses.add_frame(plan.exposure_end + 0.2, cv::Mat(), 100.0);
  pulses.camera_done(100.0);
  EXPECT_FALSE(pulses.due(plan.t_final, 100.06).now) << "pulse_train: the old rule only";
  EXPECT_TRUE(pulses.due(plan.t_final, 100.4).now);
}

TEST(MoveObservation, TheWholeExecutedMotionCoversTheWindowAndTheFirstModelStays) {
  const CommandedMove move = lab_move();
  const CapturePlan& plan = *move.plan;
  MoveObservation obs(move, options(), 0.0);
  obs.set_exposure(plan.exposure_start, plan.exposure_end);
  obs.set_executed_psf(psf_from_profile(*plan.profile, kPxPerMm, 180.0, PsfSource::Executed));
  EXPECT_FALSE(obs.has_model());
  ASSERT_TRUE(obs.set_executed_motion(plan.move.sample(0.001)));  // stage_driver/executed first
  EXPECT_TRUE(std::isinf(obs.model_end()));
  EXPECT_FALSE(obs.set_executed_motion(played_until(plan, plan.exposure_end + 0.06), true))
      << "the first model that comes is the model";
  EXPECT_TRUE(std::isinf(obs.model_end()));
  obs.camera_done(0.0);
  EXPECT_TRUE(obs.due(plan.t_final, 0.06).now) << "all is in (after the move's end too)";
}

// The exposed motion ends 0.06 s after the exposure; frames (and the fit's latency search) go
// beyond it: there the model is the plan continued from its last sample, so the 20 ms lag is
// measured as with the whole executed motion (a model held at its last sample: a standing
// carriage, which no latency explains).
TEST(MoveObservation, APlayedSoFarModelIsContinuedWithThePlan) {
  const CommandedMove move = lab_move();
  const CapturePlan& plan = *move.plan;
  double wall = 0;
  MoveObservation obs(move, options(), wall);
  obs.set_exposure(plan.exposure_start, plan.exposure_end);
  ASSERT_TRUE(obs.set_executed_motion(played_until(plan, plan.exposure_end + 0.06), true));
  feed(obs, plan, wall);  // to exposure end + 0.25 s
  const MoveResult r = obs.finish("");
  ASSERT_TRUE(r.estimate.ok()) << to_string(r.estimate.status) << ": " << r.estimate.reason;
  EXPECT_NEAR(r.estimate.fit.latency, 0.02, 0.001);
  EXPECT_LT(r.estimate.fit.residual_rms, 0.003);
}

TEST(MoveObservation, NoExposureIsReportedAfterMaxWait) {
  const CommandedMove move = lab_move();
  MoveObservation obs(move, options(), 0.0);
  EXPECT_FALSE(obs.due(move.plan->t_final, 0.5).now);  // the poll that sees the move's end
  EXPECT_FALSE(obs.due(move.plan->t_final, 2.4).now);
  const MoveObservation::Due due = obs.due(move.plan->t_final, 2.6);
  ASSERT_TRUE(due.now);
  EXPECT_EQ(due.problem, "no exposure event for the move");
  const MoveResult r = obs.finish(due.problem);
  EXPECT_FALSE(r.has_exposure);
  EXPECT_FALSE(r.psf);
}

TEST(MoveObservation, WithoutAPlanItReportsWhyAndGivesNoPsf) {
  CommandedMove move;
  move.plan_error = "limits.v_max = -1 is invalid";
  move.t_final = 3.0;
  move.x_eps = 60;
  MoveObservation obs(move, options(), 0.0);
  EXPECT_EQ(obs.move().t_final, 3.0);
  obs.set_exposure(1.0, 1.5);
  const MoveResult r = obs.finish("");
  EXPECT_TRUE(r.has_exposure);
  EXPECT_EQ(r.estimate.status, MotionStatus::InvalidInput);
  EXPECT_NE(r.estimate.reason.find("limits.v_max"), std::string::npos) << r.estimate.reason;
  EXPECT_FALSE(r.psf);
}

TEST(MoveObservation, TrackedFramesGiveTheMeasuredPsf) {
  const CommandedMove move = lab_move();
  double wall = 0;
  MoveObservation obs(move, options(), wall);
  obs.set_exposure(move.plan->exposure_start, move.plan->exposure_end);
  feed(obs, *move.plan, wall);
  EXPECT_FALSE(obs.due(move.plan->t_final + 1.0, wall).now);
  const MoveObservation::Due due = obs.due(move.plan->t_final + 1.0, wall + 0.31);
  ASSERT_TRUE(due.now);
  const MoveResult r = obs.finish(due.problem);
  ASSERT_TRUE(r.has_exposure);
  EXPECT_DOUBLE_EQ(r.window.start, move.plan->exposure_start);
  EXPECT_DOUBLE_EQ(r.window.x_eps, 60.0);
  ASSERT_TRUE(r.estimate.ok()) << to_string(r.estimate.status) << ": " << r.estimate.reason;
  EXPECT_NEAR(r.estimate.fit.latency, 0.02, 0.001);
  ASSERT_TRUE(r.psf);
  EXPECT_FALSE(r.psf->fallback);
  EXPECT_EQ(r.psf->psf.source, PsfSource::Measured);
}

// The step thread stalls for 20 ms at x_eps (the machine held it), then plays the late steps at
// twice the speed: the executed motion, and so what the frames see, is the plan warped in time.
struct StalledMotion {
  const Trajectory& plan;
  double t_stall, stall = 0.02;
  double x(double t) const {
    double d = 0;  // how late the carriage is on the plan
    if (t >= t_stall && t < t_stall + stall) d = t - t_stall;
    else if (t >= t_stall + stall && t < t_stall + 2 * stall) d = 2 * stall - (t - t_stall);
    return plan.state(t - d).x;
  }
};

// The fit's model is the executed motion when the driver sent it: a stall the executor
// recorded is no fault, so the fit finds nothing to change and the executed PSF stands. With
// the plan as its model the stall was a fault to explain with latency, scale or jumps, and the
// measured PSF could be far from the executed one (a clean-clone CI run: 120 x the planned MSE).
TEST(MoveObservation, TheExecutedMotionIsTheFitsModelSoAStallIsNoFault) {
  const CommandedMove move = lab_move();
  const CapturePlan& plan = *move.plan;
  const StalledMotion stalled{plan.move, 0.5 * (plan.exposure_start + plan.exposure_end)};
  std::vector<TrajectoryState> executed;
  for (double t : test::times(plan.move.t_begin(), plan.move.t_end(), 0.001)) {
    const double h = 1e-4;
    executed.push_back({t, stalled.x(t), (stalled.x(t + h) - stalled.x(t - h)) / (2 * h), 0.0});
  }
  const Psf executed_psf = psf_from_samples(executed, plan.exposure_start, plan.exposure_end,
                                            plan.request.x_eps, kPxPerMm, 180.0, PsfSource::Executed);
  const Psf planned = psf_from_profile(*plan.profile, kPxPerMm, 180.0);
  ASSERT_GT(psf_l1_distance(executed_psf.kernel, planned.kernel), 0.05) << "the stall must change the PSF";

  double wall = 0;
  MoveObservation obs(move, options(), wall);
  obs.set_exposure(plan.exposure_start, plan.exposure_end);
  obs.set_executed_psf(executed_psf);
  obs.set_executed_motion(executed);
  feed_motion(obs, plan, wall, stalled);
  const MoveResult r = obs.finish("");
  ASSERT_TRUE(r.estimate.ok()) << to_string(r.estimate.status) << ": " << r.estimate.reason;
  // The model explains the frames to the tracker's noise (the plan as the model: 0.016 mm).
  EXPECT_LT(r.estimate.fit.residual_rms, 0.003) << r.estimate.reason;
  EXPECT_NEAR(r.estimate.fit.latency, 0.0, 0.001);
  EXPECT_NEAR(r.estimate.fit.scale, 1.0, 1e-3);
  ASSERT_TRUE(r.psf);
  EXPECT_LE(psf_l1_distance(r.psf->psf.kernel, executed_psf.kernel), 0.02) << r.psf->reason;
}

// The executed motion as the stage driver sends it (timing/executed_motion.cpp): the steps
// (1/160 mm) at their played times, each up to 100 us late, resampled every 1 ms with the
// velocity by finite differences. That velocity carries the steps' timing to +-1 step per
// sample (~12 % here), far below what a frame resolves (5 um of position).
std::vector<TrajectoryState> played_steps(const Trajectory& plan, double steps_per_mm, int seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> late(0.0, 1e-4);
  const double x0 = plan.state(plan.t_begin()).x, x1 = plan.state(plan.t_end()).x;
  std::vector<double> step_t, step_x;
  for (long k = 1; k <= std::lround((x1 - x0) * steps_per_mm); ++k) {
    const double x = x0 + k / steps_per_mm;
    double lo = plan.t_begin(), hi = plan.t_end();  // the plan's crossing of x (monotone)
    for (int i = 0; i < 60; ++i) (plan.state(0.5 * (lo + hi)).x < x ? lo : hi) = 0.5 * (lo + hi);
    step_t.push_back(std::max(hi + late(rng), step_t.empty() ? hi : step_t.back() + 1e-9));
    step_x.push_back(x);
  }
  std::vector<double> t, x;
  std::size_t j = 0;
  for (double ti : test::times(plan.t_begin(), plan.t_end(), 0.001)) {
    while (j < step_t.size() && step_t[j] <= ti) ++j;
    t.push_back(ti);
    x.push_back(j == 0 ? x0 : step_x[j - 1]);
  }
  const std::vector<double> v = finite_difference(t, x), a = finite_difference(t, v);
  std::vector<TrajectoryState> out;
  for (std::size_t i = 0; i < t.size(); ++i) out.push_back({t[i], x[i], v[i], a[i]});
  return out;
}

// Through a constant-speed exposure (linear) a latency only shifts the motion, which the
// displacement origin absorbs: it is held, whatever the model's sampled velocity suggests. With
// the executed samples' own velocity the fit took their step jitter for information and put L
// anywhere in +-100 ms (the mock: 99 ms, the measured motion 1.2 mm off the carriage).
TEST(MoveObservation, AnExecutedConstantSpeedPassHoldsTheLatency) {
  const CommandedMove move = lab_move("linear");
  const CapturePlan& plan = *move.plan;
  for (int seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    const std::vector<TrajectoryState> executed = played_steps(plan.move, 160.0, seed);
    const Trajectory truth({std::make_shared<SampledSegment>(executed)});
    double wall = 0;
    MoveObservation obs(move, options(), wall);
    obs.set_exposure(plan.exposure_start, plan.exposure_end);
    obs.set_executed_motion(executed);
    struct Carriage {
      const Trajectory& m;
      double x(double t) const { return m.state(t).x; }
    } carriage{truth};
    feed_motion(obs, plan, wall, carriage);
    const MoveResult res = obs.finish("");
    ASSERT_TRUE(res.estimate.ok()) << to_string(res.estimate.status) << ": " << res.estimate.reason;
    const auto& held = res.estimate.unobservable;
    EXPECT_NE(std::find(held.begin(), held.end(), "latency"), held.end())
        << "latency " << res.estimate.fit.latency << " s +- " << res.estimate.fit.latency_stderr;
    double worst = 0;
    for (std::size_t i = 0; i < res.estimate.t.size(); ++i)
      worst = std::max(worst, std::abs(res.estimate.x[i] - truth.state(res.estimate.t[i]).x));
    EXPECT_LT(worst, 0.02) << "the measured motion is off the carriage";
  }
}

// 10 steps lost just before the exposure (the drive missed them; the executed motion, which
// is what the driver played, does not know): through the window the carriage is 0.5 px behind.
// The PSF used must be no further from the truth than the executed one (psf_choice once saw a
// measured PSF 28x worse than the plan's for this fault with a second camera).
TEST(MoveObservation, StepsLostJustBeforeTheExposureDoNotMakeThePsfWorse) {
  const CommandedMove move = lab_move("dwell");
  const CapturePlan& plan = *move.plan;
  const auto psf_of = [&](const auto& m) {
    std::vector<TrajectoryState> s;
    for (double t : test::times(plan.move.t_begin(), plan.move.t_end(), 0.001)) s.push_back({t, m.x(t), 0.0, 0.0});
    return psf_from_samples(s, plan.exposure_start, plan.exposure_end, plan.request.x_eps, kPxPerMm,
                            180.0, PsfSource::Executed);
  };
  const test::FaultyMotion played(plan.move);
  const Psf executed_psf = psf_of(played);
  for (const double before : {0.01, 0.03, 0.1}) {
    SCOPED_TRACE(before);
    test::FaultyMotion carriage(plan.move);
    carriage.jump_t = plan.exposure_start - before;
    carriage.jump = -10.0 / 160.0;
    const Psf truth = psf_of(carriage);
    double wall = 0;
    MoveObservation obs(move, options(), wall);
    obs.set_exposure(plan.exposure_start, plan.exposure_end);
    obs.set_executed_psf(executed_psf);
    obs.set_executed_motion(plan.move.sample(0.001));
    feed_motion(obs, plan, wall, carriage);
    const MoveResult r = obs.finish("");
    ASSERT_TRUE(r.psf);
    const double used = psf_l1_distance(r.psf->psf.kernel, truth.kernel);
    const double executed = psf_l1_distance(executed_psf.kernel, truth.kernel);
    std::printf("lost %.2f s before the window: L1 to the truth: used (%s) %.4f, executed %.4f; %s\n", before,
                to_string(r.psf->psf.source).c_str(), used, executed, r.psf->reason.c_str());
    EXPECT_LE(used, executed + 0.01) << r.psf->reason;
  }
}

TEST(MoveObservation, TooFewFramesFallBackToTheExpectedPsf) {
  const CommandedMove move = lab_move();
  MoveObservation obs(move, options(), 0.0);
  obs.set_exposure(move.plan->exposure_start, move.plan->exposure_end);
  obs.add_frame(move.plan->exposure_start, cv::Mat(), 0.0);
  const MoveResult r = obs.finish("");
  EXPECT_FALSE(r.estimate.ok());
  ASSERT_TRUE(r.psf);
  EXPECT_TRUE(r.psf->fallback);
  EXPECT_FALSE(r.psf->reason.empty());
  const Psf expected = psf_from_profile(*move.plan->profile, kPxPerMm, 180.0);
  EXPECT_EQ(r.psf->psf.source, PsfSource::Expected);
  EXPECT_EQ(cv::norm(r.psf->psf.kernel, expected.kernel, cv::NORM_INF), 0.0);
}

TEST(MoveObservation, BadOptionsAreRefused) {
  MoveObservationOptions o = options();
  o.settle_time = 0;
  EXPECT_THROW(MoveObservation(lab_move(), o, 0.0), InvalidArgument);
  o = options();
  o.stream_margin = -0.01;
  EXPECT_THROW(MoveObservation(lab_move(), o, 0.0), InvalidArgument);
  o.stream_margin = NAN;
  EXPECT_THROW(MoveObservation(lab_move(), o, 0.0), InvalidArgument);
  o = options();
  o.tracker.template_width = 2;
  EXPECT_THROW(MoveObservation(lab_move(), o, 0.0), InvalidArgument);
}

}  // namespace
}  // namespace erfinv_stage
