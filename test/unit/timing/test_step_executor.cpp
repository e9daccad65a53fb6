#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/timing/mock_drive.hpp"
#include "erfinv_stage/timing/step_executor.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;

namespace {

constexpr std::int64_t kStart = 1000000000;  // clock time of the schedule's t_begin

MockDriveConfig mock_config(const DriveConfig& d) {
  MockDriveConfig m;
  m.drive = d;
  m.home_position = 0;
  return m;
}

StepSchedule short_schedule(const DriveConfig& d) {
  return build_step_schedule(plan_capture(test::short_capture()), d);
}

void enable(MockDrive& mock) { mock.write(DriveLine::kEnable, true, 0); }

}  // namespace

TEST(StepExecutor, SimulatedTimePlaysEveryEdgeInOrderOnTime) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = short_schedule(d);
  MockDrive mock(mock_config(d));
  enable(mock);
  SimulatedClock clock(0);
  StepExecutor ex(mock, clock, ExecutorConfig{});
  const ExecutionResult r = ex.run(s, kStart);
  EXPECT_TRUE(r.completed);
  EXPECT_TRUE(r.valid);
  const auto edges = s.edges();
  ASSERT_EQ(r.edges.size(), edges.size() + 3);  // + the three idle-level edges
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const EdgeRecord& e = r.edges[i + 3];
    EXPECT_EQ(e.line, edges[i].line);
    EXPECT_EQ(e.active, edges[i].active);
    EXPECT_EQ(e.actual_ns, e.scheduled_ns) << i;  // simulated time: exactly on the deadline
    EXPECT_EQ(e.scheduled_ns, kStart + std::llround((edges[i].t - s.t_begin) * 1e9));
    if (i > 0) {
      EXPECT_GE(e.actual_ns, r.edges[i + 2].actual_ns);
    }
  }
  EXPECT_EQ(r.steps_played, s.size());
  EXPECT_NEAR(r.final_position, 20.0, 1e-12);
  EXPECT_NEAR(mock.position(), 20.0, 1e-9);
  EXPECT_EQ(mock.rule_violations(), 0u);
  EXPECT_EQ(r.stats.max_us, 0.0);
  EXPECT_EQ(r.trigger_rise_ns, kStart + std::llround((s.trigger_rise - s.t_begin) * 1e9));
  EXPECT_EQ(r.trigger_fall_ns, kStart + std::llround((s.trigger_fall - s.t_begin) * 1e9));
  EXPECT_NEAR(r.trigger_rise_x, 7.0, 2 * d.step_mm());
  EXPECT_NEAR(r.trigger_fall_x, 13.0, 2 * d.step_mm());
}

TEST(StepExecutor, InvalidScheduleTouchesNoLine) {
  DriveConfig d = test::fast_drive();
  MockDrive mock(mock_config(d));
  SimulatedClock clock(0);
  StepExecutor ex(mock, clock, ExecutorConfig{});
  const StepSchedule bad = step_schedule_from_times(d, 0, 0, 0, 1, {1e-3, 1e-3 + 1e-7}, {1, 1});
  EXPECT_THROW(ex.run(bad, kStart), InvalidArgument);
  EXPECT_EQ(mock.counters().edges, 0u);
  EXPECT_FALSE(ex.busy());
}

// Late wake-ups: the executor pushes dependent edges, so the drive never sees a rule violation;
// with that protection off, the same lateness makes the mock lose steps.
TEST(StepExecutor, LateEdgesKeepTheDriveRules) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = short_schedule(d);
  auto lateness = [](std::uint64_t n, std::int64_t) -> std::int64_t {
    return (n % 97 == 0) ? 30000 : (n % 13 == 0 ? 3000 : 0);
  };
  for (bool enforce : {true, false}) {
    MockDrive mock(mock_config(d));
    enable(mock);
    SimulatedClock clock(0, lateness);
    ExecutorConfig cfg;
    cfg.enforce_drive_rules = enforce;
    cfg.lateness_threshold_us = 10;
    StepExecutor ex(mock, clock, cfg);
    const ExecutionResult r = ex.run(s, kStart);
    EXPECT_TRUE(r.completed);
    EXPECT_GT(r.stats.over_threshold, 0u);
    EXPECT_NEAR(r.stats.max_us, 30.0, 5.0);
    if (enforce) {
      EXPECT_EQ(mock.rule_violations(), 0u);
      EXPECT_NEAR(mock.position(), 20.0, 1e-9);
    } else {
      EXPECT_GT(mock.rule_violations(), 0u);
      EXPECT_LT(mock.position(), 20.0 - d.step_mm() / 2);
    }
    for (std::size_t i = 1; i < r.edges.size(); ++i)
      EXPECT_GE(r.edges[i].actual_ns, r.edges[i - 1].actual_ns);
  }
}

// Lateness beyond the bound: abort, drop the trigger, decelerate within stop_deceleration.
TEST(StepExecutor, LatenessBeyondBoundAbortsWithStopRamp) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = short_schedule(d);
  const std::size_t n_edges = s.edges().size();
  // One 3 ms wake-up in the middle of the exposure.
  auto lateness = [n_edges](std::uint64_t n, std::int64_t) -> std::int64_t {
    return n == n_edges / 2 ? 3000000 : 0;
  };
  MockDrive mock(mock_config(d));
  enable(mock);
  SimulatedClock clock(0, lateness);
  ExecutorConfig cfg;
  cfg.abort_lateness_us = 1000;
  cfg.stop_deceleration = 5000;
  StepExecutor ex(mock, clock, cfg);
  const ExecutionResult r = ex.run(s, kStart);
  EXPECT_FALSE(r.completed);
  EXPECT_FALSE(r.valid);
  EXPECT_TRUE(r.aborted);
  EXPECT_NE(r.reason.find("late"), std::string::npos) << r.reason;
  EXPECT_GE(r.trigger_fall_ns, r.trigger_rise_ns);  // trigger dropped
  EXPECT_LT(r.final_position, 20.0);
  EXPECT_EQ(mock.rule_violations(), 0u);
  // The ramp's steps decelerate, never faster than a_stop (allowing the discrete estimate).
  std::vector<std::int64_t> ramp;
  for (const EdgeRecord& e : r.edges)
    if (e.stop_ramp && e.line == DriveLine::kStep && e.active) ramp.push_back(e.actual_ns);
  EXPECT_EQ(ramp.size(), r.ramp_steps);
  for (std::size_t i = 2; i < ramp.size(); ++i) {
    const double v1 = d.step_mm() / ((ramp[i - 1] - ramp[i - 2]) * 1e-9);
    const double v2 = d.step_mm() / ((ramp[i] - ramp[i - 1]) * 1e-9);
    EXPECT_LE(v2, v1 * (1 + 1e-9));
    EXPECT_LE((v1 - v2) / ((ramp[i] - ramp[i - 2]) * 0.5e-9), 5000 * 1.05) << i;
  }
}

// A stop request (cancel / stop service) from the middle of the move ends at rest.
TEST(StepExecutor, StopRequestEndsAtRestWithinTheLimit) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = short_schedule(d);
  MockDrive mock(mock_config(d));
  enable(mock);
  StepExecutor* exp = nullptr;
  const std::size_t stop_at = s.edges().size() / 3;
  SimulatedClock clock(0, [&](std::uint64_t n, std::int64_t) -> std::int64_t {
    if (n == stop_at && exp) exp->request_stop("test");
    return 0;
  });
  ExecutorConfig cfg;
  cfg.stop_deceleration = 20000;
  StepExecutor ex(mock, clock, cfg);
  exp = &ex;
  const ExecutionResult r = ex.run(s, kStart);
  EXPECT_TRUE(r.stopped);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("test"), std::string::npos);
  EXPECT_GT(r.ramp_steps, 0u);
  // The ramp ends at rest: its last step is as slow as a ramp's last step (sqrt(2 a h)).
  std::vector<std::int64_t> ramp;
  for (const EdgeRecord& e : r.edges)
    if (e.stop_ramp && e.line == DriveLine::kStep && e.active) ramp.push_back(e.actual_ns);
  ASSERT_GE(ramp.size(), 2u);
  const double v_last = d.step_mm() / ((ramp.back() - ramp[ramp.size() - 2]) * 1e-9);
  EXPECT_LT(v_last, 2 * std::sqrt(2 * 20000 * d.step_mm()));
  EXPECT_LT(r.final_position, 20.0);
  EXPECT_GT(r.final_position, 0.0);
  EXPECT_NEAR(mock.position(), r.final_position, 1e-9);
  EXPECT_FALSE(ex.busy());
}

TEST(StepExecutor, DedicatedThreadRunsAndReports) {
  const DriveConfig d = test::fast_drive();
  Trajectory move(test::trapezoid(0.0, 0.0, 0.5, 20.0, 2000.0));
  const StepSchedule s = build_step_schedule(move, d, 0.0, 0);
  MockDrive mock(mock_config(d));
  enable(mock);
  // Simulated time is instant: hold the player at its first wake-up until the test has tried.
  std::atomic<bool> release{false};
  SimulatedClock clock(0, [&](std::uint64_t, std::int64_t) -> std::int64_t {
    while (!release.load()) std::this_thread::yield();
    return 0;
  });
  StepExecutor ex(mock, clock, ExecutorConfig{});
  ex.start(s, kStart);
  EXPECT_TRUE(ex.busy());
  EXPECT_THROW(ex.start(s, kStart), std::logic_error);  // busy
  release = true;
  const ExecutionResult r = ex.wait();
  EXPECT_TRUE(r.valid);
  EXPECT_NEAR(r.final_position, 0.5, 1e-12);
  EXPECT_NEAR(ex.progress().position, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(ex.progress().fraction, 1.0);
}

TEST(StepExecutor, BackendDisconnectStopsAtOnce) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = short_schedule(d);
  MockDriveConfig mc = mock_config(d);
  mc.faults.disconnect_after_edges = 1000;
  MockDrive mock(mc);
  enable(mock);
  SimulatedClock clock(0);
  ExecutorConfig cfg;
  cfg.stop_deceleration = 20000;
  StepExecutor ex(mock, clock, cfg);
  const ExecutionResult r = ex.run(s, kStart);
  EXPECT_TRUE(r.backend_failed);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("disconnected"), std::string::npos) << r.reason;
  EXPECT_EQ(r.edges.size(), 999u);  // enable was edge 1
}
