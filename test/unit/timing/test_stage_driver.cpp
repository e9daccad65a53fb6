// StageDriver on the mock drive and a simulated clock: one job at a time, refusals, the
// carriage's count, and a stop or cancel that reaches any job (queued, playing, positioning).
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <thread>
#include <future>
#include <mutex>
#include <string>
#include <vector>

#include "erfinv_stage/timing/capture_job.hpp"
#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/timing/driver_status.hpp"
#include "erfinv_stage/timing/estop_monitor.hpp"
#include "erfinv_stage/timing/mock_drive.hpp"
#include "erfinv_stage/timing/positioning_job.hpp"
#include "erfinv_stage/timing/stage_driver.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;

namespace {

// Holds the worker in a job's `started` callback until opened (the job is queued, not playing).
class Gate {
 public:
  void wait() {
    std::unique_lock<std::mutex> l(m_);
    reached_ = true;
    cv_.notify_all();
    cv_.wait(l, [this] { return open_; });
  }
  void wait_reached() {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait(l, [this] { return reached_; });
  }
  void open() {
    std::lock_guard<std::mutex> l(m_);
    open_ = true;
    cv_.notify_all();
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool reached_ = false, open_ = false;
};

struct Rig {
  explicit Rig(SimulatedClock::Lateness lateness = nullptr,
               StageDriverConfig config = StageDriverConfig{0.01, 0.001, true}, StageDriver::Log warn = nullptr)
      : setup(test::stage_setup()), mock([&] {
          MockDriveConfig c;
          c.drive = setup.drive;
          return c;
        }()),
        clock(0, std::move(lateness)),
        driver(mock, clock, [] {
          ExecutorConfig e;
          e.stop_deceleration = 20000;
          return e;
        }(), setup.drive.grid(0.0), config, std::move(warn)) {
    driver.set_enabled(true);
  }
  StageDriver::JobFactory positioning(double target) {
    return [this, target](const CarriagePosition& c) { return PositioningJob::make(target, 0.0, setup, c); };
  }
  StageDriver::JobFactory capture() {
    return [this](const CarriagePosition& c) {
      const CapturePlan plan = plan_capture(test::short_capture());
      return CaptureJob::make("cap", plan.move.sample(0.002), plan, setup, c);
    };
  }
  // Submits and waits for the report. Between jobs the simulated clock moves on 1 ms, as real
  // time does (it moves only when the executor sleeps: the next job's DIR edge would otherwise
  // come within dir_hold of the last job's last step).
  JobReport run(const StageDriver::JobFactory& make, StageDriver::Callbacks cb = {}) {
    clock.advance(1000000);
    auto done = std::make_shared<std::promise<JobReport>>();
    std::future<JobReport> f = done->get_future();
    cb.done = [done](const JobReport& r) { done->set_value(r); };
    const StageDriver::Submission sub = driver.submit(make, cb);
    EXPECT_NE(sub.ticket, 0u);
    return f.get();
  }
  // Submits with the worker held in the job's `started` callback (queued, not playing) until
  // the gate opens; waits until it is held there.
  struct Held {
    StageDriver::Ticket ticket = 0;
    std::future<JobReport> report;
  };
  Held submit_held(const StageDriver::JobFactory& make, Gate& gate) {
    auto done = std::make_shared<std::promise<JobReport>>();
    Held h;
    h.report = done->get_future();
    StageDriver::Callbacks cb;
    cb.started = [&gate](const PlanClock&) { gate.wait(); };
    cb.done = [done](const JobReport& r) { done->set_value(r); };
    h.ticket = driver.submit(make, cb).ticket;
    EXPECT_NE(h.ticket, 0u);
    if (h.ticket) gate.wait_reached();
    return h;
  }
  StageSetup setup;
  MockDrive mock;
  SimulatedClock clock;
  StageDriver driver;
};

}  // namespace

TEST(StageDriver, CaptureThenPositioningKeepTheCarriageCount) {
  Rig rig;
  std::vector<std::string> order;
  StageDriver::Callbacks cb;
  cb.accepted = [&](StageDriver::Ticket) { order.push_back("accepted"); };
  cb.started = [&](const PlanClock& c) {
    order.push_back("started");
    EXPECT_EQ(c.start_ns, 11000000);  // now (1 ms) + lead 10 ms
  };
  const JobReport cap = rig.run(rig.capture(), cb);
  EXPECT_EQ((std::vector<std::string>{"accepted", "started"}), order);
  EXPECT_TRUE(cap.success) << cap.summary;
  EXPECT_EQ(cap.id, "cap");
  EXPECT_TRUE(cap.faults.empty());
  EXPECT_DOUBLE_EQ(cap.final_position, 20.0);
  EXPECT_EQ(rig.driver.carriage().count(), 16000);
  EXPECT_NEAR(rig.mock.position(), 20.0, 1e-9);
  EXPECT_GE(cap.execution.trigger_rise_ns, 0);
  EXPECT_FALSE(cap.motion.empty());
  EXPECT_NE(cap.summary.find("executed cap: 16000 steps (+0 stop-ramp), final 20 mm"), std::string::npos)
      << cap.summary;
  EXPECT_FALSE(rig.driver.busy());
  ASSERT_TRUE(rig.driver.last_report());
  EXPECT_TRUE(rig.driver.last_report()->execution.edges.empty());  // slim copy

  const JobReport back = rig.run(rig.positioning(5.0));
  EXPECT_TRUE(back.success) << back.summary;
  EXPECT_DOUBLE_EQ(back.final_position, 5.0);
  EXPECT_DOUBLE_EQ(rig.driver.position(), 5.0);
  EXPECT_EQ(back.execution.trigger_rise_ns, -1);  // no trigger on a positioning move
  // Nothing to do: no ticket, not busy.
  const StageDriver::Submission none = rig.driver.submit(rig.positioning(5.0), {});
  EXPECT_EQ(none.ticket, 0u);
  EXPECT_EQ(none.refused, StageDriver::Refusal::kNone);
  EXPECT_FALSE(rig.driver.busy());
}

TEST(StageDriver, RefusesWhileBusyOrDisabledAndBadJobsLeaveItIdle) {
  Rig rig;
  Gate gate;
  Rig::Held held = rig.submit_held(rig.positioning(10.0), gate);
  EXPECT_TRUE(rig.driver.busy());
  EXPECT_EQ(rig.driver.active_id(), "move_to 10 mm");
  EXPECT_EQ(rig.driver.submit(rig.capture(), {}).refused, StageDriver::Refusal::kBusy);
  EXPECT_FALSE(rig.driver.set_enabled(false));  // never disabled mid-move
  EXPECT_TRUE(rig.driver.enabled());
  gate.open();
  EXPECT_TRUE(held.report.get().success);

  EXPECT_THROW(rig.driver.submit(rig.positioning(500.0), {}), InvalidArgument);
  EXPECT_FALSE(rig.driver.busy());
  EXPECT_TRUE(rig.driver.set_enabled(false));
  EXPECT_EQ(rig.driver.submit(rig.positioning(1.0), {}).refused, StageDriver::Refusal::kDisabled);
  EXPECT_FALSE(rig.mock.enabled());
}

// A stop that comes while the job is still queued is held and applied when the executor
// starts: the positioning move ends at once, at rest, and reports why.
TEST(StageDriver, StopReachesAQueuedPositioningMove) {
  Rig rig;
  Gate gate;
  Rig::Held held = rig.submit_held(rig.positioning(30.0), gate);
  EXPECT_TRUE(rig.driver.stop("test stop"));
  gate.open();
  const JobReport r = held.report.get();
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.canceled);  // a stop, not this job's cancel
  EXPECT_EQ(r.execution.steps_played, 0u);
  ASSERT_FALSE(r.faults.empty());
  EXPECT_NE(r.faults.front().find("stop requested: test stop"), std::string::npos) << r.faults.front();
  EXPECT_DOUBLE_EQ(r.final_position, 0.0);
  EXPECT_FALSE(rig.driver.stop("idle"));  // nothing runs
}

// A stop while the move plays (requested from the clock's 2000th wake-up, mid-move): a stop
// ramp within the deceleration, then rest short of the target.
TEST(StageDriver, StopMidMoveEndsWithAStopRamp) {
  StageDriver* driver = nullptr;
  Rig rig([&](std::uint64_t wakeup, std::int64_t) -> std::int64_t {
    if (wakeup == 2000 && driver) driver->stop("mid-move");
    return 0;
  });
  driver = &rig.driver;
  const JobReport r = rig.run(rig.positioning(30.0));
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.execution.stopped);
  EXPECT_GT(r.execution.ramp_steps, 0u);
  EXPECT_GT(r.final_position, 0.0);
  EXPECT_LT(r.final_position, 30.0);
  EXPECT_EQ(rig.driver.carriage().count(), r.execution.final_count);
  EXPECT_NEAR(rig.mock.position(), r.final_position, 1e-9);
}

TEST(StageDriver, CancelStopsOnlyItsOwnJob) {
  Rig rig;
  Gate gate;
  Rig::Held held = rig.submit_held(rig.capture(), gate);
  const StageDriver::Ticket t = held.ticket;
  EXPECT_FALSE(rig.driver.cancel(t + 1, "someone else's"));
  EXPECT_TRUE(rig.driver.cancel(t, "goal canceled"));
  gate.open();
  const JobReport r = held.report.get();
  EXPECT_TRUE(r.canceled);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.summary.find("failed cap"), std::string::npos) << r.summary;
  EXPECT_FALSE(rig.driver.cancel(t, "too late"));
}

TEST(StageDriver, AFailingCallbackNeitherMovesNorWedgesTheDriver) {
  Rig rig;
  StageDriver::Callbacks cb;
  cb.started = [](const PlanClock&) { throw std::runtime_error("no clock mapping"); };
  const JobReport r = rig.run(rig.positioning(10.0), cb);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.error, "no clock mapping");
  EXPECT_EQ(r.faults.front(), "no clock mapping");
  EXPECT_DOUBLE_EQ(r.final_position, 0.0);
  EXPECT_EQ(rig.mock.counters().steps_taken, 0u);
  EXPECT_TRUE(rig.run(rig.positioning(10.0)).success);  // the next job runs
}

TEST(DriverStatus, LevelsFromReadyToDisconnected) {
  Rig rig;
  const auto value = [](const DriverStatus& s, const std::string& key) {
    for (const auto& [k, v] : s.values)
      if (k == key) return v;
    return std::string("?");
  };
  DriverStatus s = driver_status(rig.driver, rig.setup.drive, &rig.mock);
  EXPECT_EQ(s.level, DriverStatus::Level::kOk);
  EXPECT_EQ(s.summary, "ready");
  EXPECT_EQ(value(s, "steps_per_mm"), "800");
  ASSERT_TRUE(rig.run(rig.positioning(2.0)).success);
  // The simulated clock never runs real-time: a warning, once a move has run.
  s = driver_status(rig.driver, rig.setup.drive, &rig.mock);
  EXPECT_EQ(value(s, "position_mm"), "2");
  EXPECT_EQ(value(s, "last_move_valid"), "true");
  // A carriage that moved behind the driver's back is "position lost".
  rig.mock.home();
  s = driver_status(rig.driver, rig.setup.drive, &rig.mock);
  EXPECT_EQ(s.level, DriverStatus::Level::kWarn);
  EXPECT_NE(s.summary.find("position lost: mock carriage at 0 mm, commanded 2 mm"), std::string::npos) << s.summary;
  MockFaults f;
  f.disconnect_after_edges = 0;
  rig.mock.set_faults(f);
  EXPECT_FALSE(rig.run(rig.positioning(3.0)).success);
  s = driver_status(rig.driver, rig.setup.drive, &rig.mock);
  EXPECT_EQ(s.level, DriverStatus::Level::kError);
  EXPECT_EQ(s.summary, "drive disconnected");
}

// ---- issue 13: safety beyond ROS ----

// Slows the simulated executor to ~50 us of wall time per wakeup, so that the worker's 1 ms
// poll (heartbeat watch) and other threads see the move while it plays.
std::int64_t slow(std::uint64_t, std::int64_t) {
  std::this_thread::sleep_for(std::chrono::microseconds(50));
  return 0;
}

TEST(StageDriverSafety, PositionUnknownUntilAssertedRefusesEveryMove) {
  Rig rig(nullptr, StageDriverConfig{0.01, 0.001, false});
  EXPECT_FALSE(rig.driver.position_known());
  EXPECT_EQ(rig.driver.submit(rig.positioning(5.0), {}).refused, StageDriver::Refusal::kPositionUnknown);
  EXPECT_EQ(rig.driver.submit(rig.capture(), {}).refused, StageDriver::Refusal::kPositionUnknown);
  EXPECT_EQ(rig.mock.counters().steps_received, 0u) << "nothing may move";
  EXPECT_THROW(rig.driver.assert_position(NAN), InvalidArgument);
  ASSERT_TRUE(rig.driver.assert_position(2.0));
  EXPECT_TRUE(rig.driver.position_known());
  EXPECT_NEAR(rig.driver.position(), 2.0, rig.setup.drive.step_mm());
  const JobReport r = rig.run(rig.positioning(5.0));
  EXPECT_TRUE(r.success) << r.summary;
  EXPECT_NEAR(r.final_position, 5.0, rig.setup.drive.step_mm());
}

TEST(StageDriverSafety, HeartbeatLostStopsTheMoveOfAClientThatBeat) {
  // Watched: one beat once the move plays, then none; it stops after heartbeat_timeout.
  Rig* rig_ptr = nullptr;
  bool beaten = false;
  Rig rig([&](std::uint64_t w, std::int64_t d) {
    if (rig_ptr && !beaten) rig_ptr->driver.heartbeat();
    beaten = rig_ptr != nullptr;
    return slow(w, d);
  }, StageDriverConfig{0.01, 0.001, true, 0.05});
  rig_ptr = &rig;
  const JobReport r = rig.run(rig.positioning(30.0));
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.execution.stopped);
  EXPECT_LT(r.final_position, 30.0);
  ASSERT_FALSE(r.faults.empty());
  EXPECT_NE(r.summary.find("heartbeat"), std::string::npos) << r.summary;
}

TEST(StageDriverSafety, ABeatingClientOrOneThatNeverBeatIsNotStopped) {
  Rig* rig_ptr = nullptr;
  Rig rig([&](std::uint64_t w, std::int64_t d) {
    if (rig_ptr) rig_ptr->driver.heartbeat();  // alive throughout
    return slow(w, d);
  }, StageDriverConfig{0.01, 0.001, true, 0.05});
  rig_ptr = &rig;
  const JobReport beating = rig.run(rig.positioning(10.0));
  EXPECT_TRUE(beating.success) << beating.summary;
  rig_ptr = nullptr;
  Rig silent(slow, StageDriverConfig{0.01, 0.001, true, 0.05});  // never beats: not watched
  const JobReport r = silent.run(silent.positioning(10.0));
  EXPECT_TRUE(r.success) << r.summary;
}

TEST(StageDriverSafety, BeatsFromBeforeTheSubmissionDoNotArmTheWatch) {
  // The last client beat just before; this one never beats (rosservice call move_to).
  Rig rig(slow, StageDriverConfig{0.01, 0.001, true, 0.05});
  rig.driver.heartbeat();
  const JobReport r = rig.run(rig.positioning(30.0));
  EXPECT_TRUE(r.success) << r.summary;
}

namespace {
struct FakeEStop : EStopInput {
  std::atomic<bool> pressed{false}, broken{false};
  std::string name() const override { return "fake e-stop"; }
  bool active() override {
    if (broken) throw BackendError("line gone");
    return pressed;
  }
};
}  // namespace

TEST(StageDriverSafety, EStopStopsAMoveAndLatchesUntilReset) {
  FakeEStop input;
  Rig* rig_ptr = nullptr;
  std::atomic<std::uint64_t> wakeups{0};
  Rig rig([&](std::uint64_t w, std::int64_t d) {
    if (++wakeups == 500) input.pressed = true;  // pressed mid-move
    return slow(w, d);
  });
  rig_ptr = &rig;
  EStopMonitor monitor(input, rig.driver, 0.0005);
  const JobReport r = rig.run(rig.positioning(30.0));
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.execution.stopped);
  EXPECT_GT(r.execution.ramp_steps, 0u) << "a stop ramp within the limits";
  EXPECT_LT(r.final_position, 30.0);
  EXPECT_NE(r.summary.find("e-stop"), std::string::npos) << r.summary;
  ASSERT_TRUE(rig.driver.estop_latched());
  EXPECT_EQ(rig.driver.submit(rig.positioning(0.0), {}).refused, StageDriver::Refusal::kEStop);
  EXPECT_NE(monitor.reset().find("active"), std::string::npos) << "no reset while pressed";
  EXPECT_TRUE(rig.driver.estop_latched());
  input.pressed = false;
  EXPECT_EQ(monitor.reset(), "");
  EXPECT_FALSE(rig.driver.estop_latched());
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_FALSE(rig.driver.estop_latched()) << "released: the latch stays clear";
  // Fail-safe: an input that cannot be read is an e-stop.
  input.broken = true;
  for (int i = 0; i < 200 && !rig.driver.estop_latched(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_TRUE(rig.driver.estop_latched());
  EXPECT_NE(rig.driver.estop_reason().find("cannot read"), std::string::npos);
  (void)rig_ptr;
}

TEST(StageDriverSafety, APositioningMoveBeyondMaxMoveDurationIsRefused) {
  StageSetup setup = test::stage_setup();
  setup.max_move_duration = 600;
  const CarriagePosition carriage(setup.drive.grid(0.0));
  try {
    PositioningJob::make(10.0, 1e-9, setup, carriage);
    ADD_FAILURE() << "speed 1e-9 accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.parameter(), "move_to speed");
    EXPECT_NE(std::string(e.what()).find("max_move_duration 600"), std::string::npos) << e.what();
    EXPECT_GT(e.nearest_feasible(), 10.0 / 600) << e.what();
    EXPECT_NO_THROW(PositioningJob::make(10.0, e.nearest_feasible() * 1.001, setup, carriage));
  }
}

// The progress callbacks run at progress_priority (SCHED_FIFO) while the job plays, where the
// OS permits it (else one warning says so), and at normal scheduling with 0; the worker is
// back at its own scheduling after the job.
TEST(StageDriver, ProgressCallbacksRunAtTheirOwnPriority) {
  sched_param probe{};
  probe.sched_priority = 5;
  pthread_t self = pthread_self();
  int policy = 0;
  sched_param old{};
  pthread_getschedparam(self, &policy, &old);
  const bool permitted = pthread_setschedparam(self, SCHED_FIFO, &probe) == 0;
  if (permitted) pthread_setschedparam(self, policy, &old);
  for (const int priority : {0, 5}) {
    SCOPED_TRACE("progress_priority " + std::to_string(priority));
    StageDriverConfig config{0.01, 0.001, true};
    config.progress_priority = priority;
    std::mutex m;
    std::vector<std::string> warnings;
    Rig rig(slow, config, [&](const std::string& w) {
      std::lock_guard<std::mutex> lock(m);
      warnings.push_back(w);
    });
    std::vector<int> policies, priorities;
    StageDriver::Callbacks cb;
    cb.progress = [&](const ExecutorProgress&) {
      int p = 0;
      sched_param sp{};
      pthread_getschedparam(pthread_self(), &p, &sp);
      std::lock_guard<std::mutex> lock(m);
      policies.push_back(p), priorities.push_back(sp.sched_priority);
    };
    ASSERT_TRUE(rig.run(rig.positioning(1.0), cb).success);
    ASSERT_FALSE(policies.empty());
    const bool fifo = priority > 0 && permitted;
    for (std::size_t i = 0; i < policies.size(); ++i) {
      EXPECT_EQ(policies[i], fifo ? SCHED_FIFO : SCHED_OTHER) << i;
      if (fifo) {
        EXPECT_EQ(priorities[i], priority) << i;
      }
    }
    const bool warned = std::any_of(warnings.begin(), warnings.end(), [](const std::string& w) {
      return w.find("progress reports at normal priority") != std::string::npos;
    });
    EXPECT_EQ(warned, priority > 0 && !permitted);
  }
}
