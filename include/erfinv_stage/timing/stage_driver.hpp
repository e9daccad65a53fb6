// The stage driver without ROS: plays one StageJob at a time on a StepExecutor, on a worker
// thread of its own, and keeps what the drive is doing (the carriage's motor count, the ENABLE
// line, the last job's report). The StageDriverNodelet translates messages to jobs and reports
// to messages; everything that decides is here.
//
// Stop: stop() ends whatever job runs, capture or positioning, queued or playing: a playing
// job with the executor's stop ramp (ExecutorConfig::stop_deceleration), a queued one before
// any line moves (the start is decided under the same lock as the stop). cancel(ticket) does
// the same for one job only and marks its report canceled. Both are safe from any thread and
// return at once; wait_idle() waits for the rest.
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
#include "erfinv_stage/timing/plan_clock.hpp"
#include "erfinv_stage/timing/stage_job.hpp"
#include "erfinv_stage/timing/step_executor.hpp"

namespace erfinv_stage {

struct StageDriverConfig {
  double lead_time = 0.05;        // s from a job's start to its first edge (DIR setup, reporting)
  double progress_period = 0.05;  // s between progress callbacks while a job plays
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
  enum class Refusal { kNone, kBusy, kDisabled };
  struct Submission {
    Ticket ticket = 0;  // 0: not queued (refused, or nothing to do)
    Refusal refused = Refusal::kNone;
  };
  using Log = std::function<void(const std::string&)>;

  // `home`: the carriage's grid, count 0 at the home position (homed). The backend and clock
  // must outlive the driver. Throws InvalidArgument for a bad config.
  StageDriver(DriveBackend& backend, Clock& clock, ExecutorConfig executor, StepGrid home,
              StageDriverConfig config, Log warn = nullptr);
  ~StageDriver();  // stops a running job and joins the worker
  StageDriver(const StageDriver&) = delete;
  StageDriver& operator=(const StageDriver&) = delete;

  // Under one lock: refused while a job runs or the drive is disabled; else the factory builds
  // the job from the carriage at rest (its InvalidArgument propagates) and it is queued.
  Submission submit(const JobFactory& make, Callbacks callbacks);
  bool stop(const std::string& reason);                  // any job; false when idle
  bool cancel(Ticket ticket, const std::string& reason);  // that job only; false otherwise
  bool wait_idle(double timeout_s);                      // false on timeout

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
  // The last finished job's report without its edges and motion; none before the first.
  std::optional<JobReport> last_report() const;

 private:
  struct Active {
    Ticket ticket = 0;
    std::shared_ptr<const StageJob> job;
    Callbacks callbacks;
  };
  void work();
  void run(const Active& active);
  void request_stop_locked(const std::string& reason);
  void warn(const std::string& what) const;

  DriveBackend& backend_;
  Clock& clock_;
  StepExecutor executor_;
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
  std::optional<JobReport> last_report_;
  std::thread worker_;
};

}  // namespace erfinv_stage
