// Plays a step schedule on a drive backend with absolute deadlines on a Clock (CLOCK_MONOTONIC
// in real time, or simulated). Every edge is recorded with its scheduled and actual time.
//
// Safety, in order:
//  - the schedule is validated (validate_step_schedule) before any line is touched;
//  - the drive's rules hold on the ACTUAL edges too: an edge whose predecessor was late is
//    pushed (STEP inactive >= min pulse after its active edge, STEP active >= min pulse after
//    the last inactive edge and >= the minimum step interval after the last step, DIR setup /
//    hold), so lateness costs position accuracy, never a step the drive cannot see;
//  - a stop request (cancel, stop service) or lateness beyond abort_lateness_us ends the plan,
//    drops the trigger, and plays a stop ramp at stop_deceleration from the current state;
//    the move is then marked invalid;
//  - a BackendError (disconnect) stops at once and is reported.
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/timing/drive_backend.hpp"
#include "erfinv_stage/timing/edge_log.hpp"
#include "erfinv_stage/timing/lateness_stats.hpp"
#include "erfinv_stage/timing/realtime.hpp"
#include "erfinv_stage/timing/step_schedule.hpp"

namespace erfinv_stage {

struct ExecutorConfig {
  RealtimeConfig realtime;            // for the dedicated thread (start()); ignored on a simulated clock
  double lateness_threshold_us = 100;  // edges later than this are counted in the stats
  double abort_lateness_us = 0;        // abort the move when an edge is later than this; 0 = never
  double stop_deceleration = 0;        // mm/s^2 for stop ramps; 0 = stop at once (no ramp)
  bool enforce_drive_rules = true;     // push dependent edges after late ones (see above)
};

struct ExecutionResult {
  bool completed = false;       // the whole schedule was played
  bool valid = false;           // completed, with no stop, abort or backend failure
  bool stopped = false;         // a stop was requested (ended by a stop ramp)
  bool aborted = false;         // lateness passed abort_lateness_us (ended by a stop ramp)
  double abort_lateness_us = 0; // the bound in effect (0: never)
  bool backend_failed = false;  // the backend threw BackendError
  std::string reason;           // why it did not complete
  RealtimeStatus realtime;
  ThreadUsage usage;            // of the playing thread over the play: faults, preemptions
  std::int64_t start_ns = 0;    // clock time of the schedule's t_begin
  std::vector<EdgeRecord> edges;
  LatenessStats stats;          // over every edge played (plan and stop ramp)
  std::size_t steps_played = 0, ramp_steps = 0;
  std::int64_t final_count = 0;
  double final_position = 0;    // mm, commanded (motor count)
  std::int64_t trigger_rise_ns = -1, trigger_fall_ns = -1;  // actual; -1 = did not happen
  double trigger_rise_x = 0, trigger_fall_x = 0;            // mm, commanded position then
  std::string detail;  // what else the executor reports, one line (a servo stream's shift, ticks)
};

struct ExecutorProgress {
  bool running = false;
  double fraction = 0;    // edges played / edges planned (a stop ramp's edges not counted)
  double t = 0;           // s, plan time of the last played edge (plan or stop ramp); t_begin before
  double position = 0;    // mm, commanded
  double velocity = 0;    // mm/s, planned velocity at the last step
  double lateness_us = 0;  // of the last edge
  std::int64_t count = 0;
};

class StepExecutor {
 public:
  StepExecutor(DriveBackend& backend, Clock& clock, ExecutorConfig config);
  ~StepExecutor();
  StepExecutor(const StepExecutor&) = delete;
  StepExecutor& operator=(const StepExecutor&) = delete;

  // Plays on the calling thread; t_begin of the schedule is clock time start_ns. Throws
  // InvalidArgument (before touching any line) for a schedule that breaks the drive's rules.
  ExecutionResult run(const StepSchedule& schedule, std::int64_t start_ns);

  // Plays on a dedicated thread with the real-time settings. Validates first (throws on the
  // caller's thread). Throws std::logic_error when a schedule is still playing.
  void start(StepSchedule schedule, std::int64_t start_ns);
  // The same for a shared schedule (no copy); it must not change while it plays.
  void start(std::shared_ptr<const StepSchedule> schedule, std::int64_t start_ns);
  bool busy() const { return running_.load(); }
  // Joins the thread started by start() and returns its result.
  ExecutionResult wait();

  // Ends the current play with a stop ramp (no effect when idle). Safe from any thread.
  void request_stop(const std::string& reason);
  ExecutorProgress progress() const;
  const ExecutorConfig& config() const { return config_; }
  // The edges of the current (or last) play from index `from` on, appended to *out, while it
  // plays: EdgeLog::copy_since. Safe from any thread; the step thread never waits for it.
  std::size_t played_edges_since(std::size_t from, std::vector<EdgeRecord>* out) const {
    return played_.copy_since(from, out);
  }
  bool played_edges_overflowed() const { return played_.overflowed(); }

 private:
  ExecutionResult play(const StepSchedule& schedule, std::int64_t start_ns);

  DriveBackend& backend_;
  Clock& clock_;
  ExecutorConfig config_;

  std::thread thread_;
  ExecutionResult thread_result_;
  std::exception_ptr thread_error_;

  std::atomic<bool> running_{false};
  std::atomic<bool> stop_requested_{false};
  mutable std::mutex reason_mutex_;
  std::string stop_reason_;

  std::atomic<std::int64_t> count_{0};
  std::atomic<std::int64_t> edges_done_{0}, edges_total_{0};
  std::atomic<std::int64_t> last_late_ns_{0};
  std::atomic<double> velocity_{0}, position_{0}, plan_time_{0};
  EdgeLog played_;  // the step thread's edges, for readers while it plays
};

}  // namespace erfinv_stage
