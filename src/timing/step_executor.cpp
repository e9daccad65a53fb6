#include "erfinv_stage/timing/step_executor.hpp"

#include <pthread.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "erfinv_stage/timing/plan_clock.hpp"
#include "erfinv_stage/timing/schedule_validation.hpp"
#include "stop_ramp.hpp"

namespace erfinv_stage {

namespace {

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min() / 4;
// Long waits are cut into slices so that a stop request is seen within this time.
constexpr std::int64_t kSliceNs = 5000000;

std::int64_t ceil_ns(double s) { return static_cast<std::int64_t>(std::ceil(s * 1e9 - 1e-6)); }

// Room for the plan's edges, the idle levels and a stop ramp from top speed: no allocation while
// playing (the result's record and the played-edge log).
std::size_t record_capacity(const StepSchedule& s, const ExecutorConfig& config) {
  const DriveConfig& d = s.drive;
  std::size_t ramp_reserve = 64;
  if (config.stop_deceleration > 0)
    ramp_reserve += static_cast<std::size_t>(std::min(
        1e6, d.max_speed() * d.max_speed() / (2 * config.stop_deceleration) * d.steps_per_mm * 2));
  return s.edge_count() + ramp_reserve;
}

// What the lines last did (actual clock times), for the drive-rule gaps.
struct LineState {
  std::int64_t step_on = kNever, step_off = kNever, dir = kNever;
  bool step_active = false, trigger_active = false;
  bool dir_level = false;
  std::int64_t count = 0;
  std::int64_t last_step_index = -1;
  double last_velocity = 0;
  int last_dir = 0;
};

}  // namespace

StepExecutor::StepExecutor(DriveBackend& backend, Clock& clock, ExecutorConfig config)
    : backend_(backend), clock_(clock), config_(config) {
  // Lock memory now: mlockall of a big process takes ~100 ms, too long to do inside a move.
  if (!clock_.simulated() && config_.realtime.enabled && config_.realtime.lock_memory &&
      lock_process_memory(nullptr))
    prefault_heap(config_.realtime.prefault_heap);
}

StepExecutor::~StepExecutor() {
  if (thread_.joinable()) {
    request_stop("executor destroyed");
    thread_.join();
  }
}

void StepExecutor::request_stop(const std::string& reason) {
  {
    std::lock_guard<std::mutex> lock(reason_mutex_);
    if (!stop_requested_.load()) stop_reason_ = reason;
  }
  stop_requested_.store(true);
}

ExecutorProgress StepExecutor::progress() const {
  ExecutorProgress p;
  p.running = running_.load();
  const auto total = edges_total_.load();
  p.fraction = total > 0 ? std::min(1.0, double(edges_done_.load()) / total) : 0.0;
  p.t = plan_time_.load();
  p.position = position_.load();
  p.velocity = velocity_.load();
  p.lateness_us = last_late_ns_.load() * 1e-3;
  p.count = count_.load();
  return p;
}

ExecutionResult StepExecutor::run(const StepSchedule& schedule, std::int64_t start_ns) {
  if (running_.exchange(true)) throw std::logic_error("StepExecutor: a schedule is already playing");
  stop_requested_.store(false);
  ExecutionResult r;
  try {
    validate_step_schedule(schedule);
    played_.reset(record_capacity(schedule, config_));
    r = play(schedule, start_ns);
  } catch (...) {
    running_.store(false);
    throw;
  }
  running_.store(false);
  return r;
}

void StepExecutor::start(StepSchedule schedule, std::int64_t start_ns) {
  start(std::make_shared<const StepSchedule>(std::move(schedule)), start_ns);
}

void StepExecutor::start(std::shared_ptr<const StepSchedule> schedule, std::int64_t start_ns) {
  if (!schedule) throw std::logic_error("StepExecutor: no schedule");
  if (running_.exchange(true)) throw std::logic_error("StepExecutor: a schedule is already playing");
  try {
    validate_step_schedule(*schedule);
  } catch (...) {
    running_.store(false);
    throw;
  }
  if (thread_.joinable()) thread_.join();
  try {
    played_.reset(record_capacity(*schedule, config_));  // here, not on the step thread
  } catch (...) {
    running_.store(false);
    throw;
  }
  stop_requested_.store(false);
  thread_error_ = nullptr;
  // Progress of the new schedule from the first query on, not the last move's until play() runs.
  edges_total_.store(static_cast<std::int64_t>(schedule->edges().size()));
  edges_done_.store(0);
  plan_time_.store(schedule->t_begin);
  count_.store(schedule->count_begin);
  position_.store(schedule->position_begin());
  velocity_.store(0);
  thread_ = std::thread([this, s = std::move(schedule), start_ns]() {
    pthread_setname_np(pthread_self(), "erfinv_step");  // to find it in top -H, perf, /proc
    RealtimeStatus rt;
    if (!clock_.simulated()) rt = make_thread_realtime(config_.realtime);
    try {
      thread_result_ = play(*s, start_ns);
      thread_result_.realtime = rt;
    } catch (...) {
      thread_error_ = std::current_exception();
    }
    running_.store(false);
  });
}

ExecutionResult StepExecutor::wait() {
  if (thread_.joinable()) thread_.join();
  if (thread_error_) std::rethrow_exception(thread_error_);
  return thread_result_;
}

ExecutionResult StepExecutor::play(const StepSchedule& s, std::int64_t start_ns) {
  const DriveConfig& d = s.drive;
  const std::int64_t min_pulse = ceil_ns(d.min_pulse_width);
  const std::int64_t min_interval = ceil_ns(d.min_step_interval());
  const std::int64_t setup = ceil_ns(d.dir_setup), hold = ceil_ns(d.dir_hold);
  const std::int64_t abort_ns =
      config_.abort_lateness_us > 0 ? static_cast<std::int64_t>(config_.abort_lateness_us * 1e3) : 0;
  const PlanClock plan_clock{start_ns, s.t_begin};
  const auto to_ns = [&](double t) { return plan_clock.clock_ns(t); };
  const StepGrid grid = s.grid();

  ExecutionResult r;
  const ThreadUsage usage_start = ThreadUsage::now();
  r.start_ns = start_ns;
  r.abort_lateness_us = config_.abort_lateness_us;
  const std::vector<LineEdge> edges = s.edges();
  // Touched now (resize, then clear keeps the capacity), within the lead time: a page fault
  // mid-move waits for the process's memory-map lock, which another thread may hold.
  r.edges.resize(record_capacity(s, config_));
  r.edges.clear();
  edges_total_.store(static_cast<std::int64_t>(edges.size()));
  edges_done_.store(0);
  plan_time_.store(s.t_begin);
  backend_.prepare(s);

  LineState st;
  st.count = s.count_begin;
  count_.store(st.count);
  position_.store(s.position_begin());
  velocity_.store(0);

  // Returns false when the backend failed (already recorded in r).
  const auto emit = [&](DriveLine line, bool active, std::int64_t scheduled, bool ramp,
                        std::int32_t step) -> bool {
    const std::int64_t actual = clock_.now_ns();
    try {
      backend_.write(line, active, actual);
    } catch (const BackendError& e) {
      r.backend_failed = true;
      r.reason = std::string("backend ") + backend_.name() + " failed: " + e.what();
      return false;
    }
    r.edges.push_back({scheduled, actual, line, active, ramp, step});
    played_.append(r.edges.back());
    last_late_ns_.store(actual - scheduled);
    switch (line) {
      case DriveLine::kStep:
        if (active) {
          st.step_on = actual;
          st.step_active = true;
        } else {
          st.step_off = actual;
          st.step_active = false;
        }
        break;
      case DriveLine::kDir:
        st.dir = actual;
        st.dir_level = active;
        break;
      case DriveLine::kTrigger:
        st.trigger_active = active;
        if (step == kFramePulseStep) break;  // a short frame (pulse_train), not the exposure
        if (active) {
          r.trigger_rise_ns = actual;
          r.trigger_rise_x = position_.load();
        } else if (r.trigger_rise_ns >= 0 && r.trigger_fall_ns < 0) {
          r.trigger_fall_ns = actual;
          r.trigger_fall_x = position_.load();
        }
        break;
      case DriveLine::kEnable:
        break;
    }
    return true;
  };
  // The earliest time the drive's rules allow this edge, given what the lines actually did.
  const auto earliest = [&](DriveLine line, bool active) -> std::int64_t {
    if (!config_.enforce_drive_rules) return kNever;
    if (line == DriveLine::kStep)
      return active ? std::max({st.step_off + min_pulse, st.step_on + min_interval, st.dir + setup})
                    : st.step_on + min_pulse;
    if (line == DriveLine::kDir) return std::max(st.step_on + hold, st.step_off);
    return kNever;
  };
  // Sleeps until `target`; returns false early when a stop is requested (if interruptible).
  const auto wait_until = [&](std::int64_t target, bool interruptible) -> bool {
    for (;;) {
      if (interruptible && stop_requested_.load()) return false;
      const std::int64_t now = clock_.now_ns();
      if (target - now <= kSliceNs) {
        clock_.sleep_until(target);
        return true;
      }
      clock_.sleep_until(now + kSliceNs);
    }
  };
  const auto take_step = [&](std::int64_t count, double v, int dir, bool ramp) {
    st.count = count;
    st.last_velocity = v;
    st.last_dir = dir;
    count_.store(count);
    position_.store(grid.position(count));
    velocity_.store(v);
    if (ramp) ++r.ramp_steps;
    else ++r.steps_played;
  };

  // Idle levels and the first direction, before t_begin (the lead time covers DIR setup).
  {
    const std::int64_t now = clock_.now_ns();
    if (!emit(DriveLine::kStep, false, now, false, -1) ||
        !emit(DriveLine::kTrigger, false, now, false, -1) ||
        !emit(DriveLine::kDir, s.dir_level(s.initial_dir), now, false, -1)) {
      r.final_count = st.count;
      r.final_position = position_.load();
      return r;
    }
  }

  bool ended_early = false;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const LineEdge& e = edges[i];
    const std::int64_t deadline = to_ns(e.t);
    const std::int64_t target = std::max(deadline, earliest(e.line, e.active));
    if (!wait_until(target, /*interruptible=*/true)) {
      r.stopped = true;
      std::lock_guard<std::mutex> lock(reason_mutex_);
      r.reason = "stop requested: " + stop_reason_;
      ended_early = true;
      break;
    }
    if (!emit(e.line, e.active, deadline, false, e.step)) {
      ended_early = true;
      break;
    }
    if (e.line == DriveLine::kStep && e.active)
      take_step(s.count[e.step], s.v[e.step], s.dir[e.step], false);
    edges_done_.store(static_cast<std::int64_t>(i + 1));
    plan_time_.store(e.t);
    const std::int64_t late = r.edges.back().actual_ns - deadline;
    if (abort_ns > 0 && late > abort_ns) {
      r.aborted = true;
      r.reason = std::string("edge ") + std::to_string(i) + " (" + to_string(e.line) + ") was " +
                 std::to_string(late / 1000) + " us late, beyond abort_lateness_us " +
                 std::to_string(static_cast<long long>(config_.abort_lateness_us));
      ended_early = true;
      break;
    }
  }

  if (ended_early && !r.backend_failed) {
    // Safe stop: the exposure is void, finish the pulse, decelerate within the limits.
    bool ok = true;
    std::int64_t now = clock_.now_ns();
    if (st.trigger_active) ok = emit(DriveLine::kTrigger, false, now, true, -1);
    if (ok && st.step_active) {
      const std::int64_t t = st.step_on + min_pulse;
      wait_until(t, false);
      ok = emit(DriveLine::kStep, false, t, true, -1);
    }
    double v0 = st.last_velocity;
    now = clock_.now_ns();
    if (ok && st.step_on != kNever && std::fabs(v0) > 0 && config_.stop_deceleration > 0) {
      // No step for a while means the carriage is already slower than the plan's speed.
      const double since = (now - st.step_on) * 1e-9;
      const double dir = st.last_dir > 0 ? 1.0 : -1.0;
      v0 = dir * std::min({std::fabs(v0), d.step_mm() / std::max(since, 1e-12), d.max_speed()});
      const double t_now = plan_clock.plan_time(now);
      const StepSchedule ramp =
          stop_ramp_schedule(d, s.x_origin, st.count, t_now, v0, config_.stop_deceleration);
      if (!ramp.empty()) {
        const bool level = ramp.dir_level(ramp.initial_dir);
        if (level != st.dir_level) {
          const std::int64_t t = std::max(clock_.now_ns(), st.step_on + hold);
          wait_until(t, false);
          ok = emit(DriveLine::kDir, level, t, true, -1);
        }
        for (const LineEdge& e : ramp.edges()) {
          if (!ok) break;
          if (e.line != DriveLine::kStep) continue;
          const std::int64_t deadline = to_ns(e.t);
          wait_until(std::max(deadline, earliest(e.line, e.active)), false);
          ok = emit(e.line, e.active, deadline, true, -1);
          if (ok) plan_time_.store(e.t);
          if (ok && e.active) take_step(ramp.count[e.step], ramp.v[e.step], ramp.dir[e.step], true);
        }
      }
    }
    if (ok && st.step_active) {
      const std::int64_t t = st.step_on + min_pulse;
      wait_until(t, false);
      emit(DriveLine::kStep, false, t, true, -1);
    }
  }
  velocity_.store(0);
  r.completed = !ended_early;
  r.valid = r.completed && !r.aborted && !r.stopped && !r.backend_failed;
  r.final_count = st.count;
  r.final_position = grid.position(st.count);
  r.usage = ThreadUsage::now().since(usage_start);
  std::vector<std::int64_t> late;
  late.reserve(r.edges.size());
  for (const EdgeRecord& e : r.edges) late.push_back(e.actual_ns - e.scheduled_ns);
  r.stats = lateness_stats(std::move(late), config_.lateness_threshold_us);
  return r;
}

}  // namespace erfinv_stage
