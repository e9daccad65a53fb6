#include "erfinv_stage/timing/stage_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/timing/edge_motion_executor.hpp"

namespace erfinv_stage {

StageDriver::StageDriver(DriveBackend& backend, Clock& clock, ExecutorConfig executor, StepGrid home,
                         StageDriverConfig config, Log warn)
    : StageDriver(std::make_unique<EdgeMotionExecutor>(backend, clock, executor), nullptr, clock,
                  home, config, std::move(warn)) {}

StageDriver::StageDriver(MotionExecutor& executor, Clock& clock, StepGrid home,
                         StageDriverConfig config, Log warn)
    : StageDriver(nullptr, &executor, clock, home, config, std::move(warn)) {}

StageDriver::StageDriver(std::unique_ptr<MotionExecutor> owned, MotionExecutor* executor,
                         Clock& clock, StepGrid home, StageDriverConfig config, Log warn)
    : owned_executor_(std::move(owned)), executor_(executor ? *executor : *owned_executor_),
      clock_(clock), carriage_(home), config_(config), warn_(std::move(warn)) {
  require_in_range("lead_time", config_.lead_time, 0.0, 60.0);
  require_positive("progress_period", config_.progress_period);
  require_in_range("heartbeat_timeout", config_.heartbeat_timeout, 0.0, 3600.0);
  position_known_ = config_.position_known_at_start;
  worker_ = std::thread([this] { work(); });
}

StageDriver::~StageDriver() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
    if (busy_) request_stop_locked("driver shutting down");
  }
  wake_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void StageDriver::warn(const std::string& what) const {
  if (warn_) warn_(what);
}

StageDriver::Submission StageDriver::submit(const JobFactory& make, Callbacks callbacks) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (busy_) return {0, Refusal::kBusy};
  if (estop_) return {0, Refusal::kEStop};
  if (!enabled_) return {0, Refusal::kDisabled};
  if (!position_known_) return {0, Refusal::kPositionUnknown};
  std::shared_ptr<const StageJob> job = make(carriage_);  // at rest: nothing plays
  if (!job) return {};
  executor_.check(*job);
  const Ticket ticket = next_ticket_++;
  if (callbacks.accepted) callbacks.accepted(ticket);  // if it throws, nothing is queued
  busy_ = true;
  active_ticket_ = ticket;
  active_id_ = job->id();
  stop_pending_ = canceled_ = started_ = false;
  stop_reason_.clear();
  submitted_ns_ = clock_.now_ns();
  queued_ = Active{active_ticket_, std::move(job), std::move(callbacks)};
  wake_cv_.notify_all();
  return {active_ticket_, Refusal::kNone};
}

void StageDriver::request_stop_locked(const std::string& reason) {
  if (!stop_pending_) stop_reason_ = reason;
  stop_pending_ = true;
  if (started_) executor_.request_stop(stop_reason_);
}

bool StageDriver::stop(const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!busy_) return false;
  request_stop_locked(reason);
  return true;
}

bool StageDriver::cancel(Ticket ticket, const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!busy_ || ticket != active_ticket_) return false;
  canceled_ = true;
  request_stop_locked(reason);
  return true;
}

bool StageDriver::emergency_stop(const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!estop_) estop_reason_ = reason;
  estop_ = true;
  if (!busy_) return false;
  request_stop_locked("e-stop: " + reason);
  return true;
}

void StageDriver::reset_estop() {
  std::lock_guard<std::mutex> lock(mutex_);
  estop_ = false;
  estop_reason_.clear();
}

bool StageDriver::estop_latched() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return estop_;
}

std::string StageDriver::describe(Refusal why) const {
  switch (why) {
    case Refusal::kNone: return "";
    case Refusal::kBusy: return "busy: executing '" + active_id() + "'; cancel it or wait";
    case Refusal::kEStop: return "e-stop latched (" + estop_reason() + "); call ~reset";
    case Refusal::kPositionUnknown:
      return "the position is unknown (not homed since start-up); home the carriage and call ~assert_position";
    case Refusal::kDisabled: break;
  }
  return "the drive is disabled; call ~enable first";
}

std::string StageDriver::estop_reason() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return estop_reason_;
}

// 0 means "never": a beat at clock time <= 0 (a simulated clock's start) counts as 1 ns.
void StageDriver::heartbeat() { last_beat_ns_.store(std::max<std::int64_t>(clock_.now_ns(), 1)); }

bool StageDriver::assert_position(double x) {
  const StepGrid& g = carriage_.grid();
  const double steps = (x - g.x_origin) * g.steps_per_mm;
  require_in_range("asserted position (steps from home)", steps, -4e18, 4e18);
  std::lock_guard<std::mutex> lock(mutex_);
  if (busy_) return false;
  carriage_.set_count(std::llround(steps));
  position_known_ = true;
  return true;
}

bool StageDriver::position_known() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return position_known_;
}

// Stops the running job when its client stopped beating (see the header).
void StageDriver::watch_heartbeat() {
  if (config_.heartbeat_timeout <= 0) return;
  const std::int64_t timeout_ns = static_cast<std::int64_t>(config_.heartbeat_timeout * 1e9);
  const std::int64_t beat = last_beat_ns_.load(), now = clock_.now_ns();
  std::lock_guard<std::mutex> lock(mutex_);
  if (beat < submitted_ns_ || now - beat <= timeout_ns || stop_pending_)
    return;
  request_stop_locked("client heartbeat lost: none for " + number((now - beat) * 1e-9) +
                      " s > heartbeat_timeout " + number(config_.heartbeat_timeout) + " s");
  warn("job '" + active_id_ + "': " + stop_reason_);
}

bool StageDriver::wait_idle(double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  return idle_cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] { return !busy_; });
}

bool StageDriver::set_enabled(bool on) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (busy_) return on;  // enabled already (a job runs only when enabled); never disable mid-move
  executor_.set_enabled(on, clock_.now_ns());
  enabled_ = on;
  return true;
}

bool StageDriver::enabled() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return enabled_;
}

bool StageDriver::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return busy_;
}

std::string StageDriver::active_id() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return busy_ ? active_id_ : std::string();
}

double StageDriver::position() const {
  return playing_.load() ? executor_.progress().position : carriage_.position();
}

std::optional<JobReport> StageDriver::last_report() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_report_;
}

void StageDriver::work() {
  for (;;) {
    Active active;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_cv_.wait(lock, [this] { return queued_.has_value() || quit_; });
      if (quit_) return;
      active = std::move(*queued_);
      queued_.reset();
    }
    run(active);
  }
}

void StageDriver::run(const Active& active) {
  const StageJob& job = *active.job;
  const Callbacks& cb = active.callbacks;
  executor_.clear_history();
  JobReport rep;
  rep.id = job.id();
  // From the clock reading to the step thread's start, at real-time priority: the lead time
  // must not be spent waiting for a CPU (the thread inherits the policy, see ScopedFifo).
  std::optional<ScopedFifo> fifo;
  if (!clock_.simulated()) fifo.emplace(executor_.realtime());
  rep.clock = PlanClock{
      executor_.start_time(job, clock_.now_ns() + static_cast<std::int64_t>(config_.lead_time * 1e9)),
      job.schedule()->t_begin};
  ExecutionResult& r = rep.execution;
  r.final_count = carriage_.count();
  try {
    if (cb.started) cb.started(rep.clock);
    {
      // Start, or not: a stop that came first keeps every line still.
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_pending_) {
        r.stopped = true;
        r.reason = "stop requested: " + stop_reason_;
      } else {
        executor_.start(active.job, rep.clock.start_ns);
        playing_.store(true);
        started_ = true;
      }
    }
    fifo.reset();
    // The progress reports (mid-move messages, the mock's slices) at their own priority, below
    // the step thread's: at normal priority the loop waited up to ~3 ms for a CPU.
    std::optional<ScopedFifo> progress_fifo;
    if (config_.progress_priority > 0) {
      RealtimeConfig c;
      c.priority = config_.progress_priority;
      progress_fifo.emplace(c);
      if (!progress_fifo->raised() && !progress_fifo_warned_.exchange(true))
        warn("progress reports at normal priority: SCHED_FIFO " + std::to_string(c.priority) +
             " not permitted (README, real-time set-up)");
    }
    const auto period = std::chrono::duration<double>(config_.progress_period);
    while (executor_.busy()) {
      watch_heartbeat();
      if (cb.progress) {
        try {
          cb.progress(executor_.progress());
        } catch (const std::exception& e) {
          warn("job '" + rep.id + "': progress report failed: " + e.what());
        }
      }
      std::this_thread::sleep_for(period);
    }
    if (playing_.load()) {
      r = executor_.wait();
      rep.clock.start_ns = r.start_ns;  // where t_begin did play (a servo stream: on a tick)
    }
  } catch (const std::exception& e) {
    fifo.reset();
    rep.error = e.what();
    if (executor_.busy() || playing_.load()) {
      // The executor plays on: bring it to rest before reporting.
      executor_.request_stop("driver error: " + rep.error);
      try {
        r = executor_.wait();
      } catch (const std::exception&) {
        r = ExecutionResult{};
        r.final_count = executor_.progress().count;  // the last step it played
      }
    }
  }
  carriage_.set_count(r.final_count);
  playing_.store(false);

  rep.final_position = carriage_.position();
  rep.faults = executor_.faults();
  if (!r.reason.empty()) rep.faults.insert(rep.faults.begin(), r.reason);
  if (!rep.error.empty()) rep.faults.insert(rep.faults.begin(), rep.error);
  rep.drive_rule_violations = executor_.rule_violations();
  rep.success = r.valid && rep.drive_rule_violations == 0 && rep.error.empty();
  rep.motion = executor_.executed_motion(job, r);
  if (!executor_.ground_truth(&rep.ground_truth)) rep.ground_truth.clear();
  std::ostringstream msg;
  msg << (rep.success ? "executed " : "failed ") << rep.id << ": " << r.steps_played << " steps (+"
      << r.ramp_steps << " stop-ramp), final " << rep.final_position << " mm, lateness p50 "
      << r.stats.p50_us << " p99 " << r.stats.p99_us << " max " << r.stats.max_us << " us; step thread "
      << r.usage.minor_faults << " minor + " << r.usage.major_faults << " major page faults, "
      << r.usage.involuntary_switches << " preemptions, " << r.usage.voluntary_switches
      << " sleeps, cpu " << r.usage.cpu;
  if (!r.detail.empty()) msg << "; " << r.detail;
  if (!rep.faults.empty()) msg << "; " << rep.faults.front();
  rep.summary = msg.str();

  {
    std::lock_guard<std::mutex> lock(mutex_);
    rep.canceled = canceled_;
    // The copy kept for status queries leaves out the bulk (every edge, every motion sample).
    std::vector<EdgeRecord> edges = std::move(r.edges);
    std::vector<MotionSample> motion = std::move(rep.motion), truth = std::move(rep.ground_truth);
    last_report_ = rep;
    r.edges = std::move(edges);
    rep.motion = std::move(motion);
    rep.ground_truth = std::move(truth);
    busy_ = false;
    started_ = false;
    active_id_.clear();
  }
  idle_cv_.notify_all();
  if (cb.done) {
    try {
      cb.done(rep);
    } catch (const std::exception& e) {
      warn("job '" + rep.id + "': reporting its end failed: " + e.what());
    }
  }
}

}  // namespace erfinv_stage
