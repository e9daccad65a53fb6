// What the stage driver plays its jobs on. Two kinds share this interface, and with it the
// driver's job / stop / cancel / report flow (StageDriver):
//  - EdgeMotionExecutor: the job's step schedule, edge by edge, from a user-space real-time
//    thread onto a DriveBackend (mock STR4, libgpiod lines): soft timing on a stock kernel;
//  - ServoExecutor: one position sample per servo period into a hard-timed engine that makes
//    the pulses itself (LinuxCNC HAL's streamer -> stepgen), with its feedback per tick.
// Every method is safe from any thread unless it says otherwise.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "erfinv_stage/timing/drive_backend.hpp"
#include "erfinv_stage/timing/realtime.hpp"
#include "erfinv_stage/timing/stage_job.hpp"
#include "erfinv_stage/timing/step_executor.hpp"  // ExecutionResult, ExecutorProgress

namespace erfinv_stage {

class MotionExecutor {
 public:
  virtual ~MotionExecutor() = default;
  virtual std::string name() const = 0;  // the backend: mock, gpiod, hal
  // The real-time settings of the thread that plays (the driver raises its own thread to them
  // from the clock reading to the start, so that the lead time is not spent waiting for a CPU).
  virtual const RealtimeConfig& realtime() const = 0;

  // Throws InvalidArgument when this executor cannot play the job (beyond the job's own checks;
  // the servo executor: the interpolation error of its period). Called before it is queued.
  virtual void check(const StageJob& /*job*/) const {}
  // The clock time at which the job's t_begin will play when it may start at earliest_ns (the
  // servo executor moves it so that the exposure start falls on a servo tick).
  virtual std::int64_t start_time(const StageJob& /*job*/, std::int64_t earliest_ns) const {
    return earliest_ns;
  }
  // A new job starts: forget the last one's recorded motion, faults and counters.
  virtual void clear_history() = 0;
  // Plays the job on a thread of its own, t_begin at clock time start_ns (start_time()).
  // Throws InvalidArgument before anything moves when it cannot, std::logic_error when busy.
  virtual void start(std::shared_ptr<const StageJob> job, std::int64_t start_ns) = 0;
  virtual bool busy() const = 0;
  // Waits for the job started last and returns what it did (result.start_ns: the clock time
  // t_begin actually played at).
  virtual ExecutionResult wait() = 0;
  // Ends the current job with a stop ramp within the limits (no effect when idle).
  virtual void request_stop(const std::string& reason) = 0;
  virtual ExecutorProgress progress() const = 0;

  // The ENABLE line, while idle. Throws BackendError when it cannot be set.
  virtual void set_enabled(bool on, std::int64_t now_ns) = 0;

  // The motion the driver played during the last job, on the executor's clock: the steps at
  // their actual edge times (edge executor), HAL's stepgen feedback per tick (servo executor).
  virtual std::vector<MotionSample> executed_motion(const StageJob& job,
                                                    const ExecutionResult& result) const = 0;
  // A simulated carriage's own motion (the mock's: what the camera sees, faults included), kept
  // apart from what the driver knows. False where there is none.
  virtual bool ground_truth(std::vector<MotionSample>* /*motion*/) const { return false; }
  // While the job plays (any thread; the playing thread never waits for these):
  //  - the edges played so far from index `from` on, appended to *out (*recorded: how many so
  //    far). False where the executor cannot tell (the servo executor), or when it lost some;
  //  - the simulated carriage's motion from sample `from` on (DriveBackend::ground_truth_since).
  virtual bool played_edges_since(std::size_t /*from*/, std::vector<EdgeRecord>* /*out*/,
                                  std::size_t* /*recorded*/) const {
    return false;
  }
  virtual bool ground_truth_since(std::size_t /*from*/, std::vector<MotionSample>* /*out*/,
                                  std::size_t* /*recorded*/) const {
    return false;
  }
  virtual std::vector<std::string> faults() const = 0;
  virtual std::uint64_t rule_violations() const = 0;
  // Backend-specific values for diagnostics (key, value).
  virtual std::vector<std::pair<std::string, std::string>> status() const { return {}; }
};

}  // namespace erfinv_stage
