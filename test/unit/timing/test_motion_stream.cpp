// Reading a move while it plays: the played-edge log (the step thread writes, any thread
// reads), the mock's ground truth since sample n, the played edges' motion and trigger, and the
// resampler whose pieces are bit for bit the final resample_motion.
#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <thread>

#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/timing/edge_log.hpp"
#include "erfinv_stage/timing/executed_motion.hpp"
#include "erfinv_stage/timing/mock_drive.hpp"
#include "erfinv_stage/timing/motion_resampler.hpp"
#include "erfinv_stage/timing/played_edges.hpp"
#include "erfinv_stage/timing/step_executor.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;

namespace {

constexpr std::int64_t kStart = 2000000000;

EdgeRecord edge(std::int64_t t) { return {t, t + 7, DriveLine::kStep, true, false, static_cast<std::int32_t>(t)}; }

bool same(const EdgeRecord& a, const EdgeRecord& b) {
  return a.scheduled_ns == b.scheduled_ns && a.actual_ns == b.actual_ns && a.line == b.line &&
         a.active == b.active && a.stop_ramp == b.stop_ramp && a.step == b.step;
}

// A capture played on the mock (lag and a scale error: the truth is not the executed motion).
struct Played {
  std::shared_ptr<const StepSchedule> schedule;
  ExecutionResult result;
  std::vector<MotionSample> truth;
  CapturePlan plan;
};

Played play_capture(double lag = 0.0004) {
  Played p;
  p.plan = plan_capture(test::short_capture());
  p.schedule = std::make_shared<const StepSchedule>(build_step_schedule(p.plan, test::fast_drive()));
  MockDriveConfig mc;
  mc.drive = p.schedule->drive;
  mc.faults.lag = lag;
  mc.faults.scale_error = 0.01;
  MockDrive mock(mc);
  mock.write(DriveLine::kEnable, true, 0);
  SimulatedClock clock(0);
  StepExecutor ex(mock, clock, ExecutorConfig{});
  p.result = ex.run(*p.schedule, kStart);
  mock.ground_truth(&p.truth);
  return p;
}

void expect_same_states(const std::vector<TrajectoryState>& got, const std::vector<TrajectoryState>& want,
                        std::size_t offset, const std::string& what) {
  ASSERT_LE(offset + got.size(), want.size()) << what;
  for (std::size_t k = 0; k < got.size(); ++k) {
    const TrajectoryState& g = got[k];
    const TrajectoryState& w = want[offset + k];
    ASSERT_TRUE(g.t == w.t && g.x == w.x && g.v == w.v && g.a == w.a)
        << what << ": sample " << offset + k << " t " << g.t << " / " << w.t << " x " << g.x << " / " << w.x
        << " v " << g.v << " / " << w.v << " a " << g.a << " / " << w.a;
  }
}

// Feeds `motion` in pieces of random size; after each, the ready samples are the final ones'
// prefix, the position slices reach every known sample (two past the ready ones), and they join
// (each starts with the last of the previous one) to the final t and x.
void check_pieces(const std::vector<MotionSample>& motion, const PlanClock& clock, double t_end,
                  double dt, unsigned seed, std::size_t min_slices = 10) {
  const std::vector<TrajectoryState> whole = resample_motion(motion, clock, t_end, dt);
  MotionResampler r(clock, dt);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> piece(0, 40);
  std::vector<double> t, x;
  std::size_t slices = 0;
  const auto take = [&] {
    const MotionResampler::Positions s = r.next_positions();
    ASSERT_EQ(s.x.size(), s.t.size());
    if (s.t.empty()) return;
    if (!t.empty()) {
      ASSERT_TRUE(s.t.front() == t.back() && s.x.front() == x.back())
          << "slice " << slices << " does not start with the last sample of the one before";
    }
    const std::size_t skip = t.empty() ? 0 : 1;
    t.insert(t.end(), s.t.begin() + skip, s.t.end());
    x.insert(x.end(), s.x.begin() + skip, s.x.end());
    ++slices;
  };
  for (std::size_t i = 0; i < motion.size();) {
    const std::size_t n = std::min(piece(rng), motion.size() - i);
    r.add(motion.data() + i, n);
    i += n;
    ASSERT_LE(r.ready(), whole.size());
    if (r.ready() > 0) {
      ASSERT_NO_FATAL_FAILURE(expect_same_states(r.states(r.ready() - 1, r.ready()), whole, r.ready() - 1, "ready"));
      ASSERT_EQ(r.known(), r.ready() + 2);
    }
    ASSERT_NO_FATAL_FAILURE(take());
    ASSERT_EQ(t.size(), r.known());
  }
  r.finish(t_end);
  ASSERT_NO_FATAL_FAILURE(take());
  EXPECT_GE(slices, min_slices);
  ASSERT_EQ(t.size(), whole.size());
  for (std::size_t k = 0; k < t.size(); ++k)
    ASSERT_TRUE(t[k] == whole[k].t && x[k] == whole[k].x) << "joined slices: sample " << k;
}

}  // namespace

TEST(EdgeLog, AppendsWithinItsRoomAndCopiesSinceAnIndex) {
  EdgeLog log;
  log.reset(3);
  std::vector<EdgeRecord> out;
  EXPECT_EQ(log.copy_since(0, &out), 0u);
  log.append(edge(1));
  log.append(edge(2));
  EXPECT_EQ(log.copy_since(0, &out), 2u);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(same(out[1], edge(2)));
  log.append(edge(3));
  log.append(edge(4));  // no room: dropped, never reallocated
  EXPECT_TRUE(log.overflowed());
  EXPECT_EQ(log.copy_since(2, &out), 3u);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(same(out[2], edge(3)));
  EXPECT_EQ(log.copy_since(5, &out), 3u);  // past the end: nothing, the count
  EXPECT_EQ(out.size(), 3u);
  log.reset(3);  // a new play: empty, the overflow forgotten
  EXPECT_FALSE(log.overflowed());
  EXPECT_EQ(log.copy_since(0, nullptr), 0u);
}

TEST(EdgeLog, AReaderWhileTheWriterAppendsSeesEveryRecordInOrder) {
  constexpr std::size_t kN = 200000;
  EdgeLog log;
  log.reset(kN);
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::size_t i = 0; i < kN; ++i) log.append(edge(static_cast<std::int64_t>(i)));
    done.store(true);
  });
  std::vector<EdgeRecord> seen;
  std::size_t reads = 0;
  for (;;) {
    const bool last = done.load();
    log.copy_since(seen.size(), &seen);
    ++reads;
    if (last) break;
  }
  writer.join();
  ASSERT_EQ(seen.size(), kN);
  for (std::size_t i = 0; i < kN; ++i) ASSERT_TRUE(same(seen[i], edge(static_cast<std::int64_t>(i)))) << i;
  EXPECT_FALSE(log.overflowed());
  RecordProperty("reads", static_cast<int>(reads));
}

TEST(StepExecutor, PlayedEdgesAreTheResultsEdgesReadWhileItPlays) {
  const Played p = play_capture();
  MockDriveConfig mc;
  mc.drive = p.schedule->drive;
  MockDrive mock(mc);
  mock.write(DriveLine::kEnable, true, 0);
  SimulatedClock clock(0);
  StepExecutor ex(mock, clock, ExecutorConfig{});
  ex.start(p.schedule, kStart);
  std::vector<EdgeRecord> seen;
  std::vector<MotionSample> truth;
  std::size_t truth_n = 0;
  while (ex.busy()) {
    ex.played_edges_since(seen.size(), &seen);
    ASSERT_TRUE(mock.ground_truth_since(truth_n, &truth, &truth_n));
  }
  const ExecutionResult r = ex.wait();
  ex.played_edges_since(seen.size(), &seen);
  mock.ground_truth_since(truth_n, &truth, &truth_n);
  ASSERT_EQ(seen.size(), r.edges.size());
  for (std::size_t i = 0; i < seen.size(); ++i) ASSERT_TRUE(same(seen[i], r.edges[i])) << i;
  EXPECT_FALSE(ex.played_edges_overflowed());
  std::vector<MotionSample> whole;
  mock.ground_truth(&whole);
  ASSERT_EQ(truth.size(), whole.size());
  ASSERT_EQ(truth_n, whole.size());
  for (std::size_t i = 0; i < whole.size(); ++i)
    ASSERT_TRUE(truth[i].t_ns == whole[i].t_ns && truth[i].x == whole[i].x) << i;
  // A cleared history reads back as fewer samples than asked from.
  mock.clear_history();
  std::size_t n = 0;
  mock.ground_truth_since(truth_n, &truth, &n);
  EXPECT_LT(n, truth_n);
}

TEST(PlayedEdges, MotionAndTriggerAreTheResultsInAnyPieces) {
  const Played p = play_capture();
  const std::vector<MotionSample> want = executed_motion(*p.schedule, p.result);
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> piece(0, 25);
  PlayedEdges played(p.schedule, p.result.start_ns);
  std::vector<MotionSample> got;
  for (std::size_t i = 0; i < p.result.edges.size();) {
    const std::size_t n = std::min(piece(rng), p.result.edges.size() - i);
    played.add(p.result.edges.data() + i, n, &got);
    i += n;
  }
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i)
    ASSERT_TRUE(got[i].t_ns == want[i].t_ns && got[i].x == want[i].x) << i;
  ASSERT_GE(p.result.trigger_fall_ns, 0);
  EXPECT_EQ(played.trigger_rise_ns(), p.result.trigger_rise_ns);
  EXPECT_EQ(played.trigger_fall_ns(), p.result.trigger_fall_ns);
  EXPECT_EQ(played.trigger_rise_x(), p.result.trigger_rise_x);
  EXPECT_EQ(played.trigger_fall_x(), p.result.trigger_fall_x);
  EXPECT_FALSE(played.stopping());
  EXPECT_FALSE(played.trigger_fell_on_stop());
  EXPECT_EQ(played.edges(), p.result.edges.size());
}

TEST(PlayedEdges, AStopsTriggerFallIsVoid) {
  const Played p = play_capture();
  PlayedEdges played(p.schedule, kStart);
  std::vector<MotionSample> m;
  played.add({{0, kStart + 10, DriveLine::kTrigger, true, false, -1},
              {0, kStart + 20, DriveLine::kTrigger, false, true, -1}}, &m);
  EXPECT_TRUE(played.stopping());
  EXPECT_TRUE(played.trigger_fell_on_stop());
  EXPECT_EQ(m.size(), 1u);  // the start position only
}

TEST(MotionResampler, PiecesOfTheGroundTruthAreTheFinalSamplesAndSlicesJoin) {
  const Played p = play_capture();
  const PlanClock clock{p.result.start_ns, p.schedule->t_begin};
  for (unsigned seed : {1u, 2u, 3u})
    ASSERT_NO_FATAL_FAILURE(check_pieces(p.truth, clock, p.plan.move.t_end(), 0.001, seed));
  ASSERT_NO_FATAL_FAILURE(check_pieces(p.truth, clock, p.plan.move.t_end(), 0.00037, 4));  // off any step grid
}

TEST(MotionResampler, PiecesOfTheExecutedMotionAreTheFinalSamples) {
  const Played p = play_capture();
  const PlanClock clock{p.result.start_ns, p.schedule->t_begin};
  ASSERT_NO_FATAL_FAILURE(check_pieces(executed_motion(*p.schedule, p.result), clock, p.plan.move.t_end(), 0.001, 5));
  // A stop before the plan's end: the grid holds the last position on to t_end.
  const std::vector<MotionSample> m = {{kStart, 0.0}, {kStart + 3000000, 1.0}, {kStart + 3000000, 2.0}, {kStart + 9000000, 3.0}};
  ASSERT_NO_FATAL_FAILURE(check_pieces(m, PlanClock{kStart, 0.0}, 0.02, 0.001, 6, 2));
}

TEST(MotionResampler, NothingIsReadyUntilLaterMotionFixesItAndBadInputIsRefused) {
  const PlanClock clock{kStart, 0.0};
  MotionResampler r(clock, 0.001);
  const std::vector<MotionSample> first = {{kStart, 0.0}};
  r.add(first);
  EXPECT_EQ(r.ready(), 0u);
  const std::vector<MotionSample> later = {{kStart + 10000000, 1.0}};
  r.add(later);  // the grid 0 .. 9 ms is fixed; v and a of the last two wait for more
  EXPECT_EQ(r.known(), 10u);
  EXPECT_EQ(r.ready(), 8u);
  EXPECT_DOUBLE_EQ(r.ready_until(), 0.007);
  r.finish(0.0);
  EXPECT_EQ(r.ready(), 11u);
  EXPECT_TRUE(test::throws_naming([&] { r.add(later); }, {"after finish"}));
  EXPECT_TRUE(test::throws_naming([&] { MotionResampler(clock, 0.0); }, {"executed sample dt"}));
  MotionResampler empty(clock, 0.001);
  EXPECT_TRUE(test::throws_naming([&] { empty.finish(1.0); }, {"executed motion samples"}));
  EXPECT_TRUE(empty.next_positions().t.empty());
}

TEST(StepSchedule, EdgeCountIsTheNumberOfEdges) {
  const Played p = play_capture();
  EXPECT_EQ(p.schedule->edge_count(), p.schedule->edges().size());
}
