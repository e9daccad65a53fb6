// CaptureStream: what the stage driver sends mid-move equals what the move's end will send. A
// capture is played on the mock, then shown to the stream as it was played (an executor whose
// edges and ground truth appear up to a clock time that moves on 5 ms a poll); its mid-move
// exposure, PSF, exposed executed motion and ground-truth slices are compared with the final
// messages capture_outcome builds from the whole play.
#include "erfinv_stage/ros/capture_stream.hpp"

#include <gtest/gtest.h>

#include "erfinv_stage/ros/capture_outcome.hpp"
#include "erfinv_stage/ros/conversions.hpp"
#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/timing/executed_motion.hpp"
#include "erfinv_stage/timing/mock_drive.hpp"
#include "erfinv_stage/timing/step_executor.hpp"
#include "../timing/timing_test_util.hpp"

using namespace erfinv_stage;

namespace {

constexpr std::int64_t kStart = 3000000000;
constexpr double kLag = 0.0004, kLatency = 0.002;

DriveConfig drive() { return test::fast_drive(); }

CaptureRequest request() {
  CaptureRequest r;
  r.profile.name = "erfinv";
  r.profile.tau = 0.5;
  r.profile.gamma = 3.0;
  r.profile.entry_speed = 50;
  r.xf = 20;
  r.x_eps = 10;
  r.limits.travel_max = 120;
  r.limits.v_max = 250;
  r.limits.a_max = 20000;
  return r;
}

// The played edges and ground truth of a finished play, shown up to clock time `until`.
class Replay : public MotionExecutor {
 public:
  Replay(ExecutionResult r, std::vector<MotionSample> truth, bool edges_readable)
      : r_(std::move(r)), truth_(std::move(truth)), readable_(edges_readable) {}
  std::int64_t until = 0;

  bool played_edges_since(std::size_t from, std::vector<EdgeRecord>* out, std::size_t* recorded) const override {
    if (!readable_) return false;
    std::size_t n = 0;
    while (n < r_.edges.size() && r_.edges[n].actual_ns <= until) ++n;
    for (std::size_t i = from; i < n; ++i) out->push_back(r_.edges[i]);
    *recorded = n;
    return true;
  }
  bool ground_truth_since(std::size_t from, std::vector<MotionSample>* out, std::size_t* recorded) const override {
    std::size_t n = 0;
    while (n < truth_.size() && truth_[n].t_ns - static_cast<std::int64_t>(kLag * 1e9) <= until) ++n;
    for (std::size_t i = from; i < n; ++i) out->push_back(truth_[i]);
    *recorded = n;
    return true;
  }
  std::string name() const override { return "replay"; }
  const RealtimeConfig& realtime() const override { return rt_; }
  void clear_history() override {}
  void start(std::shared_ptr<const StageJob>, std::int64_t) override {}
  bool busy() const override { return false; }
  ExecutionResult wait() override { return r_; }
  void request_stop(const std::string&) override {}
  ExecutorProgress progress() const override { return {}; }
  void set_enabled(bool, std::int64_t) override {}
  std::vector<MotionSample> executed_motion(const StageJob&, const ExecutionResult&) const override { return {}; }
  std::vector<std::string> faults() const override { return {}; }
  std::uint64_t rule_violations() const override { return 0; }

 private:
  ExecutionResult r_;
  std::vector<MotionSample> truth_;
  bool readable_;
  RealtimeConfig rt_;
};

struct Capture {
  StageDriverParams params;
  std::shared_ptr<const CaptureJob> job;
  StageTrajectory goal;
  JobReport report;
  ros::Time t_zero{1000, 0};

  Capture() {
    params.truth_slice_period = 0;  // a slice at every poll (the polls here come faster than 5 ms)
    StageSetup setup;
    setup.limits = request().limits;
    setup.drive = drive();
    setup.positioning_speed = 50;
    setup.positioning_accel = 500;
    const CapturePlan plan = plan_capture(request());
    job = CaptureJob::make("cap", plan.move.sample(0.002), plan, setup, CarriagePosition(drive().grid(0.0)));
    goal = to_msg(plan, 0.002, "cap");
    MockDriveConfig mc;
    mc.drive = drive();
    mc.faults.lag = kLag;
    mc.faults.scale_error = 0.01;
    MockDrive mock(mc);
    mock.write(DriveLine::kEnable, true, 0);
    SimulatedClock clock(0);
    StepExecutor ex(mock, clock, ExecutorConfig{});
    report.execution = ex.run(*job->schedule(), kStart);
    report.clock = PlanClock{kStart, job->schedule()->t_begin};
    report.motion = executed_motion(*job->schedule(), report.execution);
    mock.ground_truth(&report.ground_truth);
  }
};

struct Sent {
  std::int64_t at = 0;  // clock time of the poll
  StageTrajectory msg;
};

// positions_only: t and x (the slices carry no v and a).
void expect_prefix(const StageTrajectory& part, const StageTrajectory& whole, std::size_t offset,
                   const std::string& what, bool positions_only = false) {
  ASSERT_LE(offset + part.t.size(), whole.t.size()) << what;
  for (std::size_t k = 0; k < part.t.size(); ++k)
    ASSERT_TRUE(part.t[k] == whole.t[offset + k] && part.x[k] == whole.x[offset + k] &&
                (positions_only || (part.v[k] == whole.v[offset + k] && part.a[k] == whole.a[offset + k])))
        << what << ": sample " << offset + k;
}

}  // namespace

TEST(CaptureStream, MidMoveMessagesAreTheFinalOnesAndSlicesJoinToTheGroundTruth) {
  Capture c;
  const CaptureOutcome out = capture_outcome(*c.job, c.report, c.goal, c.params, c.t_zero, kLatency);
  ASSERT_TRUE(out.exposed);
  ASSERT_TRUE(out.ground_truth);
  Replay replay(c.report.execution, c.report.ground_truth, true);
  CaptureStream stream(c.job, c.goal, c.params, c.report.clock, c.t_zero, kLatency, true);
  std::optional<Sent> exposure_at, executed_at;
  std::optional<ExposureEvent> exposure;
  std::optional<PSF> psf;
  std::optional<StageTrajectory> exposed_truth;
  std::vector<StageTrajectory> slices;
  const std::int64_t end_ns = c.report.execution.edges.back().actual_ns;
  for (replay.until = kStart; replay.until < end_ns; replay.until += 5000000) {
    ExecutorProgress pr;
    pr.t = c.report.clock.plan_time(replay.until);
    CaptureStreamMessages m = stream.poll(pr, replay);
    if (m.exposure) {
      ASSERT_FALSE(exposure) << "the exposure went out twice";
      exposure = m.exposure;
      psf = m.psf;
      exposed_truth = m.exposed_ground_truth;
      exposure_at = Sent{replay.until, {}};
    }
    if (m.exposed_executed) {
      ASSERT_FALSE(executed_at) << "the exposed motion went out twice";
      executed_at = Sent{replay.until, *m.exposed_executed};
    }
    if (m.ground_truth_slice) slices.push_back(*m.ground_truth_slice);
  }
  const auto last = stream.last_slice(replay);
  ASSERT_TRUE(last);
  slices.push_back(*last);

  const CapturePlan& plan = c.job->plan();
  // The exposure and the PSF: the final ones, sent within a poll of exposure end + latency + margin.
  ASSERT_TRUE(exposure);
  EXPECT_TRUE(*exposure == out.result.exposure);
  EXPECT_TRUE(stream.exposure_sent());
  const double due = plan.exposure_end + kLatency + c.params.early_exposure_margin;
  EXPECT_GE(c.report.clock.plan_time(exposure_at->at), due);
  EXPECT_LT(c.report.clock.plan_time(exposure_at->at), due + 0.0101);
  ASSERT_TRUE(psf);
  EXPECT_TRUE(stream.psf_sent());
  EXPECT_TRUE(*psf == out.result.psf);
  // The mock's exposed ground truth: the final one's first samples, past the camera's exposure end.
  ASSERT_TRUE(exposed_truth);
  expect_prefix(*exposed_truth, *out.ground_truth, 0, "exposed ground truth");
  EXPECT_GE(exposed_truth->t.back(), out.ground_truth->exposure_end);
  EXPECT_EQ(exposed_truth->exposure_start, out.ground_truth->exposure_start);
  EXPECT_EQ(exposed_truth->exposure_end, out.ground_truth->exposure_end);
  EXPECT_EQ(exposed_truth->exposure_start_x, out.ground_truth->exposure_start_x);

  // The exposed executed motion: ~executed's first samples, to the first at or past exposure end +
  // early_motion_margin; everything else as ~executed.
  ASSERT_TRUE(executed_at);
  const StageTrajectory& ex = executed_at->msg;
  const StageTrajectory& fin = out.result.executed;
  const double t_cut = plan.exposure_end + c.params.early_motion_margin;
  expect_prefix(ex, fin, 0, "exposed executed");
  ASSERT_GE(ex.t.size(), 2u);
  EXPECT_GE(ex.t.back(), t_cut);
  EXPECT_LT(ex.t[ex.t.size() - 2], t_cut);
  EXPECT_LT(ex.t.size(), fin.t.size());
  EXPECT_LT(c.report.clock.plan_time(executed_at->at), t_cut + 0.0101);
  StageTrajectory same = ex;
  same.t = fin.t, same.x = fin.x, same.v = fin.v, same.a = fin.a, same.t_final = fin.t_final;
  EXPECT_TRUE(same == fin) << "header, spec or exposure fields differ from ~executed";
  EXPECT_EQ(ex.t_final, ex.t.back());

  // Slices: positions only; each starts with the last sample of the one before; together, the
  // ground truth's t and x.
  ASSERT_GT(slices.size(), 50u);
  StageTrajectory joined = slices.front();
  for (std::size_t i = 0; i < slices.size(); ++i) {
    const StageTrajectory& s = slices[i];
    ASSERT_FALSE(s.t.empty());
    ASSERT_EQ(s.x.size(), s.t.size());
    ASSERT_TRUE(s.v.empty() && s.a.empty()) << "slice " << i << " carries v or a";
    EXPECT_EQ(s.t_final, s.t.back());
    if (i == 0) continue;
    ASSERT_TRUE(s.t.front() == joined.t.back() && s.x.front() == joined.x.back())
        << "slice " << i << " does not continue slice " << i - 1;
    joined.t.insert(joined.t.end(), s.t.begin() + 1, s.t.end());
    joined.x.insert(joined.x.end(), s.x.begin() + 1, s.x.end());
    EXPECT_EQ(s.header.stamp, out.ground_truth->header.stamp);
    EXPECT_EQ(s.header.frame_id, out.ground_truth->header.frame_id);
    EXPECT_EQ(s.trajectory_id, "cap");
  }
  ASSERT_EQ(joined.t.size(), out.ground_truth->t.size());
  expect_prefix(joined, *out.ground_truth, 0, "joined slices", true);
  // The planned trigger window + latency.
  EXPECT_DOUBLE_EQ(slices.front().exposure_start, c.job->schedule()->trigger_rise + kLatency);
  EXPECT_DOUBLE_EQ(slices.front().exposure_end, c.job->schedule()->trigger_fall + kLatency);
}

TEST(CaptureStream, NothingEarlyWhereTheEdgesCannotBeRead) {
  Capture c;
  Replay replay(c.report.execution, {}, false);
  CaptureStream stream(c.job, c.goal, c.params, c.report.clock, c.t_zero, 0.0, false);
  for (replay.until = kStart; replay.until < kStart + 2000000000; replay.until += 5000000) {
    ExecutorProgress pr;
    pr.t = c.report.clock.plan_time(replay.until);
    const CaptureStreamMessages m = stream.poll(pr, replay);
    ASSERT_FALSE(m.exposure || m.psf || m.exposed_executed || m.ground_truth_slice || m.exposed_ground_truth);
  }
  EXPECT_FALSE(stream.exposure_sent());
  EXPECT_FALSE(stream.last_slice(replay));
}

// With send_slice, each slice goes to it during the poll (before the exposure's PSF is built),
// not into the result: the same slices, the exposure still in the result.
TEST(CaptureStream, SendSliceGetsTheSlicesAtOnce) {
  Capture c;
  Replay replay(c.report.execution, c.report.ground_truth, true);
  CaptureStream plain(c.job, c.goal, c.params, c.report.clock, c.t_zero, kLatency, true);
  CaptureStream sending(c.job, c.goal, c.params, c.report.clock, c.t_zero, kLatency, true);
  std::vector<StageTrajectory> want, got;
  bool exposure = false;
  const std::int64_t end_ns = c.report.execution.edges.back().actual_ns;
  for (replay.until = kStart; replay.until < end_ns; replay.until += 5000000) {
    ExecutorProgress pr;
    pr.t = c.report.clock.plan_time(replay.until);
    const CaptureStreamMessages a = plain.poll(pr, replay);
    if (a.ground_truth_slice) want.push_back(*a.ground_truth_slice);
    const std::size_t before = got.size();
    const CaptureStreamMessages b = sending.poll(pr, replay, [&](const StageTrajectory& s) { got.push_back(s); });
    ASSERT_FALSE(b.ground_truth_slice);
    ASSERT_EQ(got.size() - before, a.ground_truth_slice ? 1u : 0u);
    ASSERT_EQ(bool(b.exposure), bool(a.exposure));
    exposure |= bool(b.exposure);
  }
  EXPECT_TRUE(exposure);
  ASSERT_GT(got.size(), 50u);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(got[i].t == want[i].t && got[i].x == want[i].x) << i;
}
