// The per-edge lateness series of the stage driver's ~lateness: plan times by the execution's
// clock mapping, early edges as 0, decimation that keeps every run's latest edge (so the maximum
// survives any cap), and the statistics of every edge.
#include <gtest/gtest.h>

#include <algorithm>

#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/timing/lateness_series.hpp"
#include "erfinv_stage/timing/mock_drive.hpp"
#include "erfinv_stage/timing/step_executor.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;

namespace {

constexpr std::int64_t kStart = 2000000000;

// Edges every 1 ms from plan time t_begin, each late by late_us[i].
ExecutionResult result_with(const std::vector<double>& late_us) {
  ExecutionResult r;
  r.start_ns = kStart;
  std::vector<std::int64_t> late_ns;
  for (std::size_t i = 0; i < late_us.size(); ++i) {
    const std::int64_t scheduled = kStart + static_cast<std::int64_t>(i) * 1000000;
    const auto l = static_cast<std::int64_t>(late_us[i] * 1e3);
    r.edges.push_back({scheduled, scheduled + l, DriveLine::kStep, i % 2 == 0, false, -1});
    late_ns.push_back(l);
  }
  r.stats = lateness_stats(late_ns, 100);
  return r;
}

}  // namespace

TEST(LatenessSeries, EveryEdgeOnPlanTimeBelowTheCap) {
  const ExecutionResult r = result_with({5, 0, -3, 250});
  const PlanClock clock{kStart, 1.5};
  const LatenessSeries s = lateness_series(r, clock, 10, 20000);
  ASSERT_EQ(s.t.size(), 4u);
  ASSERT_EQ(s.lateness_us.size(), 4u);
  EXPECT_EQ(s.edges_per_point, 1u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(s.t[i], 1.5 + 1e-3 * i) << i;
  EXPECT_DOUBLE_EQ(s.lateness_us[0], 5);
  EXPECT_DOUBLE_EQ(s.lateness_us[2], 0) << "an early edge counts as 0, as in LatenessStats";
  EXPECT_DOUBLE_EQ(s.lateness_us[3], 250);
  EXPECT_EQ(s.stats.edges, 4u);
  EXPECT_DOUBLE_EQ(s.stats.max_us, 250);
  EXPECT_DOUBLE_EQ(s.abort_lateness_us, 20000);
}

TEST(LatenessSeries, DecimationKeepsTheLatestEdgeOfEachRun) {
  std::vector<double> late(1000, 2.0);
  late[417] = 900;  // one spike
  late[999] = 40;
  const ExecutionResult r = result_with(late);
  const LatenessSeries s = lateness_series(r, PlanClock{kStart, 0.0}, 7, 0);
  EXPECT_EQ(s.edges_per_point, 143u);  // ceil(1000 / 7)
  ASSERT_EQ(s.t.size(), 7u);
  EXPECT_LE(s.t.size(), 7u);
  EXPECT_DOUBLE_EQ(*std::max_element(s.lateness_us.begin(), s.lateness_us.end()), 900);
  // The spike's run (edges 286..428) is shown at the spike's own time.
  EXPECT_DOUBLE_EQ(s.t[2], 417e-3);
  EXPECT_DOUBLE_EQ(s.lateness_us[2], 900);
  EXPECT_DOUBLE_EQ(s.t[6], 999e-3);  // the short last run (edges 858..999)
  EXPECT_DOUBLE_EQ(s.lateness_us[6], 40);
  EXPECT_TRUE(std::is_sorted(s.t.begin(), s.t.end()));
  // The statistics stay those of every edge.
  EXPECT_EQ(s.stats.edges, 1000u);
  EXPECT_DOUBLE_EQ(s.stats.p50_us, 2);
}

TEST(LatenessSeries, NoEdgesNoPoints) {
  const LatenessSeries s = lateness_series(ExecutionResult{}, PlanClock{}, 1, 0);
  EXPECT_TRUE(s.t.empty());
  EXPECT_TRUE(s.lateness_us.empty());
  EXPECT_EQ(s.stats.edges, 0u);
}

TEST(LatenessSeries, BadCapOrBoundNamesTheValue) {
  const ExecutionResult r = result_with({1, 2});
  EXPECT_TRUE(test::throws_naming([&] { lateness_series(r, PlanClock{}, 0, 0); },
                                  {"max_points", "0", ">= 1"}));
  EXPECT_TRUE(test::throws_naming([&] { lateness_series(r, PlanClock{}, 10, -1); },
                                  {"abort_lateness_us", "-1"}));
}

// A real play on a simulated clock: one late wake-up shows at its edge's plan time; the idle
// levels the executor sets at its start (clock 0, 2 s before t_begin here) are not points.
TEST(LatenessSeries, FromAPlayedSchedule) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule schedule = build_step_schedule(plan_capture(test::short_capture()), d);
  const std::size_t n = schedule.edges().size();
  SimulatedClock clock(0, [n](std::uint64_t k, std::int64_t) -> std::int64_t {
    return k == n / 3 ? 700000 : 0;  // 700 us
  });
  MockDriveConfig mc;
  mc.drive = d;
  MockDrive mock(mc);
  mock.write(DriveLine::kEnable, true, 0);
  StepExecutor ex(mock, clock, ExecutorConfig{});
  const ExecutionResult r = ex.run(schedule, kStart);
  ASSERT_TRUE(r.completed);
  const PlanClock pc{kStart, schedule.t_begin};
  const LatenessSeries s = lateness_series(r, pc, 500, 5000);
  EXPECT_LE(s.t.size(), 500u);
  const auto peak = std::max_element(s.lateness_us.begin(), s.lateness_us.end());
  EXPECT_NEAR(*peak, 700, 1);
  EXPECT_DOUBLE_EQ(*peak, r.stats.max_us);
  EXPECT_GE(s.t.front(), schedule.t_begin);
  EXPECT_LE(s.t.back(), schedule.t_end + 1e-9);
}
