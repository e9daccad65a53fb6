// The stage driver without ROS: plays one StageJob at a time on a MotionExecutor (edges on a
// drive backend, or servo samples into LinuxCNC HAL), on a worker thread of its own, and keeps
// what the drive is doing (the carriage's motor count, the ENABLE line, the last job's report). The StageDriverNodelet translates messages to jobs and reports
// to messages; everything that decides is here.
//
// Stop: stop() ends whatever job runs, capture or positioning, queued or playing: a playing
// job with the executor's stop ramp (ExecutorConfig::stop_deceleration), a queued one before
// any line moves (the start is decided under the same lock as the stop). cancel(ticket) does
// the same for one job only and marks its report canceled. Both are safe from any thread and
// return at once; wait_idle() waits for the rest.
//
// Safety beyond the client's good will:
//  - Position: open loop, so after a start the carriage's position is unknown until the user
//    asserts it (assert_position: homed by hand, or measured); until then every job is refused
//    (Refusal::kPositionUnknown). StageDriverConfig::position_known_at_start skips this (mock).
//  - E-stop: emergency_stop() ends any job with the stop ramp and latches: every job is refused
//    (kEStop) until reset_estop(). EStopMonitor (estop_monitor.hpp) feeds it from an input line.
//  - Heartbeat: with heartbeat_timeout > 0, a job during which heartbeat() was called is
//    stopped when no heartbeat comes for heartbeat_timeout: its client is gone. A job whose
//    client never beats is not watched. Beats from before the submission do not count: the
//    topic is shared, and the last client's beats must not arm the watch on the next job (a
//    `rosservice call move_to` right after a capture).
//
// Threads: submit / stop / cancel / set_enabled take one mutex. submit() calls the job factory
// and `accepted` under it, on the caller's thread; the worker never holds it while it calls
// started / progress / done, so those may take the caller's locks (actionlib's) freely.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "erfinv_stage/timing/carriage_position.hpp"
#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/timing/drive_backend.hpp"
#include "erfinv_stage/timing/motion_executor.hpp"
#include "erfinv_stage/timing/plan_clock.hpp"
#include "erfinv_stage/timing/stage_job.hpp"
#include "erfinv_stage/timing/step_executor.hpp"

namespace erfinv_stage {

struct StageDriverConfig {
  double lead_time = 0.05;        // s from a job's start to its first edge (DIR setup, reporting)
  double progress_period = 0.05;  // s between progress callbacks while a job plays
  bool position_known_at_start = false;  // true: the carriage is at `home` (else assert first)
  double heartbeat_timeout = 0;   // s; 0: no heartbeat watch (see above)
  // SCHED_FIFO priority of the progress callbacks while a job plays (0: normal scheduling),
  // below the step thread's; where the OS refuses, normal scheduling and one warning.
  int progress_priority = 0;
};

// What became of a job.
struct JobReport {
  std::string id;
  PlanClock clock;                  // the execution's plan time <-> clock time
  ExecutionResult execution;        // what the executor played (default when it never started)
  std::string error;                // it could not start or the executor threw
  std::vector<std::string> faults;  // error, the executor's reason, then the backend's faults
  std::uint64_t drive_rule_violations = 0;
  double final_position = 0;        // mm, commanded (the carriage's count after the job)
  bool canceled = false;            // ended by cancel(ticket)
  bool success = false;             // played whole: no stop, abort, fault, drive-rule violation
  std::vector<MotionSample> motion; // executed_motion() of the job: what the driver played
  std::vector<MotionSample> ground_truth;  // the backend's, where it has one (the mock)
  std::string summary;              // one line: outcome, steps, final position, lateness
};

class StageDriver {
 public:
  using Ticket = std::uint64_t;
  // Builds a job from the carriage at rest; throws InvalidArgument for a bad request, or
  // returns null when there is nothing to do (already there).
  using JobFactory = std::function<std::shared_ptr<const StageJob>(const CarriagePosition&)>;
  struct Callbacks {
    // Called by submit() under the driver's lock once the job is queued, before it can start
    // (actionlib's setAccepted); it must not call back into the driver.
    std::function<void(Ticket)> accepted;
    std::function<void(const PlanClock&)> started;           // before the first edge
    std::function<void(const ExecutorProgress&)> progress;   // every progress_period
    std::function<void(const JobReport&)> done;              // at rest, once idle again
  };
  enum class Refusal { kNone, kBusy, kDisabled, kPositionUnknown, kEStop };
  struct Submission {
    Ticket ticket = 0;  // 0: not queued (refused, or nothing to do)
    Refusal refused = Refusal::kNone;
  };
  // Why a submission was refused and what the user does about it (names the ~ services).
  std::string describe(Refusal why) const;
  using Log = std::function<void(const std::string&)>;

  // `home`: the carriage's grid, count 0 at the home position (homed). The backend (or
  // executor) and clock must outlive the driver. Throws InvalidArgument for a bad config.
  // Edges on a drive backend (an EdgeMotionExecutor of its own):
  StageDriver(DriveBackend& backend, Clock& clock, ExecutorConfig executor, StepGrid home,
              StageDriverConfig config, Log warn = nullptr);
  // Any executor (the servo stream into HAL, say):
  StageDriver(MotionExecutor& executor, Clock& clock, StepGrid home, StageDriverConfig config,
              Log warn = nullptr);
  ~StageDriver();  // stops a running job and joins the worker
  StageDriver(const StageDriver&) = delete;
  StageDriver& operator=(const StageDriver&) = delete;

  // Under one lock: refused while a job runs or the drive is disabled; else the factory builds
  // the job from the carriage at rest, the executor checks it (an InvalidArgument of either
  // propagates) and it is queued.
  Submission submit(const JobFactory& make, Callbacks callbacks);
  bool stop(const std::string& reason);                  // any job; false when idle
  bool cancel(Ticket ticket, const std::string& reason);  // that job only; false otherwise
  bool wait_idle(double timeout_s);                      // false on timeout

  // Latches the e-stop and stops any job (returns true when one ran). Any thread.
  bool emergency_stop(const std::string& reason);
  void reset_estop();
  bool estop_latched() const;
  std::string estop_reason() const;  // "" when not latched
  // The client of the running job is alive (see above). Any thread, lock-free.
  void heartbeat();
  // The carriage is at x (mm, rounded to the nearest step; must be finite). Refused (false)
  // while a job runs. Makes the position known.
  bool assert_position(double x);
  bool position_known() const;

  // The ENABLE line. Disabling while a job runs is refused (returns false); enabling while
  // one runs is a no-op (true). Throws BackendError when the line is gone.
  bool set_enabled(bool on);
  bool enabled() const;

  bool busy() const;
  std::string active_id() const;                  // "" when idle
  double position() const;                        // mm, commanded (live while playing)
  bool playing() const { return playing_.load(); }
  ExecutorProgress progress() const { return executor_.progress(); }
  const CarriagePosition& carriage() const { return carriage_; }
  const MotionExecutor& executor() const { return executor_; }
  // The last finished job's report without its edges and motion; none before the first.
  std::optional<JobReport> last_report() const;

 private:
  struct Active {
    Ticket ticket = 0;
    std::shared_ptr<const StageJob> job;
    Callbacks callbacks;
  };
  StageDriver(std::unique_ptr<MotionExecutor> owned, MotionExecutor* executor, Clock& clock,
              StepGrid home, StageDriverConfig config, Log warn);
  void work();
  void run(const Active& active);
  void request_stop_locked(const std::string& reason);
  void watch_heartbeat();
  void warn(const std::string& what) const;

  std::unique_ptr<MotionExecutor> owned_executor_;  // the edge executor of the first constructor
  MotionExecutor& executor_;
  Clock& clock_;
  CarriagePosition carriage_;
  StageDriverConfig config_;
  Log warn_;

  mutable std::mutex mutex_;
  std::condition_variable wake_cv_, idle_cv_;
  bool busy_ = false, enabled_ = false, quit_ = false;
  std::optional<Active> queued_;
  Ticket active_ticket_ = 0, next_ticket_ = 1;
  std::string active_id_;
  bool stop_pending_ = false, canceled_ = false, started_ = false;
  std::string stop_reason_;
  std::atomic<bool> playing_{false};
  std::atomic<bool> progress_fifo_warned_{false};  // once per driver
  bool position_known_ = false, estop_ = false;
  std::string estop_reason_;
  std::int64_t submitted_ns_ = 0;               // the running job's submission
  std::atomic<std::int64_t> last_beat_ns_{0};   // 0: never
  std::optional<JobReport> last_report_;
  std::thread worker_;
};

}  // namespace erfinv_stage
