// The HAL backend against a real LinuxCNC HAL session (config/hal/sim.hal: software stepgen on
// a 20 us base thread, 1 ms servo thread, POSIX non-realtime here). Skipped, saying why, only
// when HAL cannot run on this machine (erfinv_hal --check).
#include <gtest/gtest.h>

#include <optional>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <future>
#include <memory>
#include <thread>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/timing/capture_job.hpp"
#include "erfinv_stage/timing/drive_backend.hpp"
#include "erfinv_stage/timing/estop_monitor.hpp"
#include "erfinv_stage/timing/hal_servo_executor.hpp"
#include "erfinv_stage/timing/stage_driver.hpp"
#include "hal_session.hpp"
#include "hal_ticks.hpp"
#include "timing_test_util.hpp"

namespace erfinv_stage {
namespace {

// 160 steps/mm (200 x 4 / 5 mm): the capture's peak step rate stays well below the software
// stepgen's 25 kHz on a 20 us base thread.
StageSetup hal_setup() {
  StageSetup s = test::stage_setup();
  s.drive = DriveConfig{};
  return s;
}

HalServoConfig hal_config(const StageSetup& s) {
  HalServoConfig c;
  c.drive = s.drive;
  c.max_speed = std::min(s.limits.v_max, s.drive.max_speed());
  c.max_accel = s.limits.a_max;
  c.stop_deceleration = 200;  // a ramp of many ticks from the window's ~8 mm/s
  c.sampling.position_lead = kStepgenLagPeriods * c.sampling.period;
  c.lead_time = 0.2;  // the writer's margin on a loaded, non-RT machine
  c.realtime.enabled = true;  // SCHED_FIFO where permitted (a warning otherwise)
  return c;
}

class HalBackend : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    why_not_ = test::HalSession::unavailable();
    if (why_not_.empty()) {
      session_ = new test::HalSession("sim.hal");
      if (!session_->ready()) why_not_ = "HAL did not start: " + session_->log();
    }
  }
  static void TearDownTestSuite() {
    delete session_;
    session_ = nullptr;
  }
  void SetUp() override {
    if (!why_not_.empty()) GTEST_SKIP() << "LinuxCNC HAL unavailable: " << why_not_;
  }

  struct Run {
    JobReport report;
    std::vector<HalServoExecutor::Tick> ticks;
    ServoTimeline timeline;
  };
  // One capture through the driver on HAL; `during` runs while it plays.
  Run capture(HalServoConfig c, const std::function<void(StageDriver&)>& during = nullptr) {
    const StageSetup setup = hal_setup();
    MonotonicClock clock;
    if (const char* dump = std::getenv("ERFINV_HAL_TICKS_CSV")) c.tick_log = dump;  // for a look
    HalServoExecutor hal(clock, c);
    StageDriver driver(hal, clock, setup.drive.grid(0.0), StageDriverConfig{0.01, 0.005, true});
    driver.set_enabled(true);
    const CapturePlan plan = plan_capture(test::short_capture());
    std::shared_ptr<const CaptureJob> job;
    auto done = std::make_shared<std::promise<JobReport>>();
    std::future<JobReport> f = done->get_future();
    StageDriver::Callbacks cb;
    cb.done = [done](const JobReport& r) { done->set_value(r); };
    const auto sub = driver.submit([&](const CarriagePosition& carriage) {
      return job = CaptureJob::make("cap", plan.move.sample(0.002), plan, setup, carriage);
    }, cb);
    Run r;
    if (sub.ticket == 0) {  // refused: no report will come
      ADD_FAILURE() << "the driver refused the capture (refusal " << static_cast<int>(sub.refused) << ")";
      return r;
    }
    if (during) during(driver);
    if (f.wait_for(std::chrono::seconds(120)) != std::future_status::ready) {
      ADD_FAILURE() << "no report within 120 s";
      driver.stop("test timeout");
      driver.wait_idle(10);
      return r;
    }
    r.report = f.get();
    r.ticks = hal.ticks();
    TriggerConfig wide;
    r.timeline = servo_timeline(job->move(), c.sampling,
                                ExposureWindow{job->schedule()->trigger_rise, job->schedule()->trigger_fall, 0.0}, wide);
    return r;
  }

  static std::string why_not_;
  static test::HalSession* session_;
};
std::string HalBackend::why_not_;
test::HalSession* HalBackend::session_ = nullptr;

TEST_F(HalBackend, CaptureFollowsThePlanAndTriggersOnItsTick) {
  const StageSetup setup = hal_setup();
  const Run r = capture(hal_config(setup));
  ASSERT_TRUE(r.report.success) << r.report.summary;
  const double step = 1.0 / setup.drive.steps_per_mm, T = 0.001;
  double worst = 0, worst_on_time = 0;
  std::size_t rise = r.ticks.size(), high = 0, plan_ticks = 0, on_time = 0, late_over = 0;
  const CapturePlan plan = plan_capture(test::short_capture());
  const std::vector<double> late = test::relative_lateness(r.ticks, T);
  for (std::size_t k = 0; k < r.ticks.size(); ++k) {
    const auto& t = r.ticks[k];
    if (t.ramp) continue;
    ++plan_ticks;
    EXPECT_NEAR(t.t, r.timeline.plan_time(static_cast<std::size_t>(t.stream_tick)), 1e-9);
    double L = 0;
    const double allowance = test::following_allowance(r.ticks, late, plan.move, k, step, &L);
    const double err = std::fabs(t.x - t.x_plan);
    worst = std::max(worst, err);
    // Asserted on the ticks the servo thread ran on time (non-realtime POSIX HAL on a shared
    // machine: a tick milliseconds late lets the stepgen run its missed ticks back to back, an
    // error of the machine, not of the stream); the late ones are counted and printed.
    if (L < 200e-6) {
      ++on_time, worst_on_time = std::max(worst_on_time, err);
      EXPECT_LE(err, allowance) << "tick " << k << " t " << t.t << " late " << L;
    } else if (err > allowance) {
      ++late_over;
    }
    if (t.trigger) {
      rise = std::min(rise, static_cast<std::size_t>(t.stream_tick));
      ++high;
    }
  }
  std::printf("following error max %.4f mm = %.2f steps over %zu ticks; on the %zu ticks less than 200 us late "
              ": max %.4f mm = %.2f steps; %zu late ticks beyond the allowance; %s\n", worst, worst / step,
              plan_ticks, on_time, worst_on_time, worst_on_time / step, late_over, r.report.summary.c_str());
  ASSERT_EQ(plan_ticks, r.timeline.ticks);
  // The trigger rises on the planned tick and stays high tau / T ticks (+-1).
  EXPECT_NEAR(static_cast<double>(rise), static_cast<double>(r.timeline.trigger_begin), 1.0);
  EXPECT_NEAR(static_cast<double>(high), 0.5 / 0.001, 1.0);
  EXPECT_NEAR(r.report.final_position, 20.0, step);
}

TEST_F(HalBackend, CancelMidMoveRampsWithinTheDecelerationThenRests) {
  HalServoConfig c = hal_config(hal_setup());
  const Run r = capture(c, [](StageDriver& d) {
    for (int i = 0; i < 400 && d.progress().fraction < 0.4; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    d.stop("test cancel");
  });
  EXPECT_FALSE(r.report.success);
  EXPECT_TRUE(r.report.execution.stopped) << r.report.summary;
  std::size_t first_ramp = 0;
  while (first_ramp < r.ticks.size() && !r.ticks[first_ramp].ramp) ++first_ramp;
  ASSERT_LT(first_ramp, r.ticks.size()) << "no stop ramp";
  ASSERT_GT(first_ramp, 10u);
  // The commanded ramp (what the streamer put out, tick by tick) decelerates within
  // stop_deceleration: second differences / T^2, +1% for rounding.
  const double T = c.sampling.period;
  double a_worst = 0;
  for (std::size_t k = first_ramp; k + 1 < r.ticks.size(); ++k) {
    if (!r.ticks[k].fresh || !r.ticks[k + 1].fresh) continue;
    const double a = (r.ticks[k + 1].x_cmd - 2 * r.ticks[k].x_cmd + r.ticks[k - 1].x_cmd) / (T * T);
    a_worst = std::max(a_worst, std::fabs(a));
  }
  const double v0 = plan_capture(test::short_capture()).move.state(r.ticks[first_ramp - 1].t).v;
  std::printf("stop ramp from %.2f mm/s: commanded deceleration max %.1f mm/s^2 (limit %.0f)\n", v0,
              a_worst, c.stop_deceleration);
  EXPECT_GT(std::fabs(v0), 1.0);
  EXPECT_GT(a_worst, 0.5 * c.stop_deceleration);  // a ramp, not a jump to rest
  EXPECT_LE(a_worst, 1.01 * c.stop_deceleration);
  // Then rest: the carriage reaches the command's last position within 1 step and stays.
  const double x_rest = r.ticks.back().x;
  ASSERT_GT(r.ticks.size(), first_ramp + 20);
  for (std::size_t k = r.ticks.size() - 20; k < r.ticks.size(); ++k) EXPECT_EQ(r.ticks[k].x, x_rest) << k;
  EXPECT_NEAR(x_rest, r.ticks.back().x_cmd, 1.0 / 160.0 + 1e-9);
  EXPECT_NEAR(r.report.final_position, x_rest, 1e-9);
}

TEST_F(HalBackend, StalledWriterIsAnUnderrunAndInvalidatesTheMove) {
  HalServoConfig c = hal_config(hal_setup());
  c.stall_at_tick = 300;  // mid-move; the stall outlasts the lead (0.2 s)
  c.stall_time = 0.6;
  const Run r = capture(c);
  EXPECT_FALSE(r.report.success);
  EXPECT_FALSE(r.report.execution.valid);
  EXPECT_TRUE(r.report.execution.aborted);
  ASSERT_FALSE(r.report.faults.empty());
  EXPECT_NE(r.report.faults.front().find("underrun"), std::string::npos) << r.report.summary;
  // The stepgen held the last sample: the carriage is at rest where the stream ended.
  ASSERT_GT(r.ticks.size(), 20u);
  EXPECT_NEAR(r.report.final_position, r.ticks.back().x, 1e-9);
}

TEST_F(HalBackend, StartUpFailsNamingWhatIsMissing) {
  const StageSetup setup = hal_setup();
  MonotonicClock clock;
  HalServoConfig c = hal_config(setup);
  c.streamer = 5;
  try {
    HalServoExecutor hal(clock, c);
    ADD_FAILURE() << "started without streamer.5";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("streamer.5"), std::string::npos) << e.what();
  }
  c = hal_config(setup);
  c.sampling.period = 0.002;
  try {
    HalServoExecutor hal(clock, c);
    ADD_FAILURE() << "started with the wrong servo period";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("expected 2000000 ns"), std::string::npos) << e.what();
  }
  c = hal_config(setup);
  c.stepgen = "stepgen.3";
  try {
    HalServoExecutor hal(clock, c);
    ADD_FAILURE() << "started without stepgen.3";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("stepgen.3.position-cmd"), std::string::npos) << e.what();
  }
}

// The component's e-stop pin, netted at start-up to a signal the .hal file drives (here set by
// hand, as the e-stop chain would), stops a running move through the EStopMonitor and latches.
TEST_F(HalBackend, TheEStopPinIsNettedToItsSignalAndLatchesTheDriver) {
  const auto halcmd = [](const std::string& args) { return std::system(("halcmd -s " + args + " >/dev/null 2>&1").c_str()); };
  halcmd("newsig erfinv-test-estop bit");  // may exist from an earlier run of this suite
  ASSERT_EQ(halcmd("sets erfinv-test-estop 0"), 0);
  HalServoConfig c = hal_config(hal_setup());
  c.estop_signal = "erfinv-test-estop";
  MonotonicClock clock;
  HalServoExecutor hal(clock, c);
  EXPECT_FALSE(hal.estop_pin());
  StageDriver driver(hal, clock, hal_setup().drive.grid(0.0), StageDriverConfig{0.01, 0.005, true});
  driver.set_enabled(true);
  ReadEStop input("HAL pin estop", [&hal] { return hal.estop_pin(); });
  EStopMonitor monitor(input, driver, 0.001);
  ASSERT_EQ(halcmd("sets erfinv-test-estop 1"), 0);
  for (int i = 0; i < 200 && !driver.estop_latched(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_TRUE(hal.estop_pin());
  EXPECT_TRUE(driver.estop_latched()) << "the monitor did not see the pin within 1 s";
  EXPECT_FALSE(monitor.reset().empty()) << "reset while the pin is still TRUE";
  ASSERT_EQ(halcmd("sets erfinv-test-estop 0"), 0);
  EXPECT_TRUE(monitor.reset().empty());
  EXPECT_FALSE(driver.estop_latched());
}

// No session (the lock keeps erfinv_hal sessions out): a clear start-up error. In a fresh
// process (a death test re-runs the binary): a process that attached to HAL once stays mapped.
TEST(HalBackendAbsent, StartUpSaysHalIsNotRunning) {
  if (!test::HalSession::unavailable().empty()) GTEST_SKIP() << test::HalSession::unavailable();
  // The parent holds the lock; the death test's child re-runs this body and must not wait
  // for it (it would wait for good).
  std::optional<test::HalLock> lock;
  if (GTEST_FLAG_GET(internal_run_death_test).empty()) lock.emplace();
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        MonotonicClock clock;
        try {
          HalServoExecutor hal(clock, hal_config(hal_setup()));
        } catch (const BackendError& e) {
          std::fprintf(stderr, "%s\n", e.what());
          std::exit(3);
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(3), "HAL is not running|streamer.0 .*missing");  // the last session's memory may linger a moment
}

}  // namespace
}  // namespace erfinv_stage
