#include <gtest/gtest.h>

#include <cmath>

#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/timing/mock_drive.hpp"
#include "erfinv_stage/timing/step_executor.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;

namespace {

constexpr std::int64_t kStart = 1000000;

struct MockRun {
  ExecutionResult result;
  MockDriveCounters counters;
  std::vector<MotionSample> motion;
  std::vector<MockExposure> exposures;
  double position = 0;
  std::vector<std::string> faults;
};

MockRun run_on_mock(const StepSchedule& s, const MockFaults& faults, bool enabled = true) {
  MockDriveConfig mc;
  mc.drive = s.drive;
  mc.faults = faults;
  MockDrive mock(mc);
  if (enabled) mock.write(DriveLine::kEnable, true, 0);
  SimulatedClock clock(0);
  StepExecutor ex(mock, clock, ExecutorConfig{});
  MockRun r;
  r.result = ex.run(s, kStart);
  r.counters = mock.counters();
  mock.ground_truth(&r.motion);
  r.exposures = mock.exposures();
  r.position = mock.position();
  r.faults = mock.faults();
  return r;
}

StepSchedule capture(const DriveConfig& d) { return build_step_schedule(plan_capture(test::short_capture()), d); }

// Edges written straight to the drive, to check its rule checks without the executor's care.
struct Bench {
  explicit Bench(const DriveConfig& d) : mock([&] { MockDriveConfig c; c.drive = d; return c; }()) {
    mock.write(DriveLine::kEnable, true, 0);
    mock.write(DriveLine::kDir, true, 0);
  }
  void step(std::int64_t t, std::int64_t width) {
    mock.write(DriveLine::kStep, true, t);
    mock.write(DriveLine::kStep, false, t + width);
  }
  MockDrive mock;
};

}  // namespace

TEST(MockDrive, CleanRunIntegratesPositionAndReportsGroundTruth) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = capture(d);
  const MockRun r = run_on_mock(s, MockFaults{});
  EXPECT_EQ(r.counters.steps_taken, s.size());
  EXPECT_EQ(r.counters.steps_lost, 0u);
  EXPECT_NEAR(r.position, 20.0, 1e-9);
  ASSERT_EQ(r.motion.size(), s.size() + 1);  // start + one sample per step
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_EQ(r.motion[k + 1].t_ns, kStart + std::llround((s.t[k] - s.t_begin) * 1e9));
    EXPECT_NEAR(r.motion[k + 1].x, s.position_after(k), 1e-9);
  }
  ASSERT_EQ(r.exposures.size(), 1u);
  EXPECT_EQ(r.exposures[0].start_ns, r.result.trigger_rise_ns);
  EXPECT_TRUE(r.faults.empty());
}

TEST(MockDrive, RuleChecksLoseStepsLikeARealDrive) {
  DriveConfig d = test::fast_drive();  // min pulse 1 us, max rate 200 kHz, DIR 5 us
  {
    Bench b(d);
    b.step(100000, 2000);
    b.step(200000, 500);  // pulse too short
    EXPECT_EQ(b.mock.counters().pulse_width_violations, 1u);
    EXPECT_EQ(b.mock.counters().steps_taken, 1u);
  }
  {
    Bench b(d);
    b.step(100000, 2000);
    b.step(103000, 1000);  // 3 us after the last step: above 200 kHz
    EXPECT_EQ(b.mock.counters().step_rate_violations, 1u);
    EXPECT_EQ(b.mock.counters().steps_lost, 1u);
  }
  {
    Bench b(d);
    b.step(100000, 2000);
    b.mock.write(DriveLine::kDir, false, 200000);
    b.step(202000, 2000);  // DIR setup 2 us < 5 us
    EXPECT_EQ(b.mock.counters().dir_setup_violations, 1u);
    b.step(300000, 2000);
    b.mock.write(DriveLine::kDir, true, 302500);  // DIR hold 2.5 us < 5 us: the step is lost
    EXPECT_EQ(b.mock.counters().dir_hold_violations, 1u);
    EXPECT_EQ(b.mock.counters().steps_taken, 1u);
    EXPECT_NEAR(b.mock.position(), d.step_mm(), 1e-12);
    EXPECT_EQ(b.mock.rule_violations(), 2u);
  }
  {
    Bench b(d);
    b.mock.write(DriveLine::kEnable, false, 50000);
    b.step(100000, 2000);
    EXPECT_EQ(b.mock.counters().steps_while_disabled, 1u);
    EXPECT_NEAR(b.mock.position(), 0.0, 1e-12);
  }
}

TEST(MockDrive, FaultTorqueLimitMissesStepsOnlyAboveIt) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = capture(d);  // erfinv entry at v_e 50: about 3200 mm/s^2
  MockFaults f;
  f.torque_accel_limit = 100000;  // well above the plan
  EXPECT_EQ(run_on_mock(s, f).counters.torque_misses, 0u);
  f.torque_accel_limit = 1500;  // below the window's entry acceleration
  const MockRun r = run_on_mock(s, f);
  EXPECT_GT(r.counters.torque_misses, 0u);
  EXPECT_LT(r.position, 20.0 - d.step_mm() / 2);
  EXPECT_FALSE(r.faults.empty());
}

TEST(MockDrive, FaultConstantLagShiftsTheGroundTruth) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = capture(d);
  MockFaults f;
  f.lag = 2e-3;
  const MockRun r = run_on_mock(s, f);
  for (std::size_t k = 0; k < s.size(); k += 97)
    EXPECT_EQ(r.motion[k + 1].t_ns, kStart + std::llround((s.t[k] - s.t_begin) * 1e9) + 2000000);
  EXPECT_NEAR(r.position, 20.0, 1e-9);
}

TEST(MockDrive, FaultScaleErrorScalesTheTravel) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = capture(d);
  MockFaults f;
  f.scale_error = 0.01;  // the real drive takes 1 % more steps per mm
  const MockRun r = run_on_mock(s, f);
  EXPECT_NEAR(r.position, 20.0 / 1.01, 1e-9);
}

TEST(MockDrive, FaultTriggerLatencyDelaysTheExposure) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = capture(d);
  MockFaults f;
  f.trigger_latency = 150e-6;
  const MockRun r = run_on_mock(s, f);
  ASSERT_EQ(r.exposures.size(), 1u);
  EXPECT_EQ(r.exposures[0].start_ns, r.result.trigger_rise_ns + 150000);
  EXPECT_EQ(r.exposures[0].end_ns, r.result.trigger_fall_ns + 150000);
}

TEST(MockDrive, FaultStallAfterNSteps) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = capture(d);
  MockFaults f;
  f.stall_after_steps = 1000;
  const MockRun r = run_on_mock(s, f);
  EXPECT_EQ(r.counters.steps_taken, 1000u);
  EXPECT_EQ(r.counters.stall_misses, s.size() - 1000);
  EXPECT_NEAR(r.position, 1000 * d.step_mm(), 1e-9);
  EXPECT_TRUE(r.result.completed);  // open loop: the executor cannot know
}

TEST(MockDrive, FaultDisconnect) {
  const DriveConfig d = test::fast_drive();
  const StepSchedule s = capture(d);
  MockFaults f;
  f.disconnect_after_edges = 50;
  const MockRun r = run_on_mock(s, f);
  EXPECT_TRUE(r.result.backend_failed);
  ASSERT_FALSE(r.faults.empty());
  bool found = false;
  for (const auto& m : r.faults) found |= m.find("disconnected") != std::string::npos;
  EXPECT_TRUE(found);
}

TEST(MockDrive, DisabledDriveIgnoresSteps) {
  const DriveConfig d = test::fast_drive();
  const MockRun r = run_on_mock(capture(d), MockFaults{}, /*enabled=*/false);
  EXPECT_EQ(r.counters.steps_taken, 0u);
  EXPECT_NEAR(r.position, 0.0, 1e-12);
}

TEST(MockDrive, HomeResetsToTheHomePosition) {
  MockDriveConfig mc;
  mc.drive = test::fast_drive();
  mc.home_position = 12.5;
  MockDrive mock(mc);
  EXPECT_DOUBLE_EQ(mock.position(), 12.5);
  Bench b(mc.drive);
  MockFaults bad;
  bad.scale_error = NAN;
  EXPECT_THROW(mock.set_faults(bad), InvalidArgument);
}
