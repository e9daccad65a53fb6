#include "erfinv_stage/timing/hal_servo_executor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "erfinv_stage/core/errors.hpp"
#include "hal_link.hpp"

namespace erfinv_stage {

namespace {

// Ticks are u32 on the stream: compare them as a signed distance (wraps after 49 days at 1 kHz).
std::int64_t tick_diff(std::uint32_t a, std::uint32_t b) {
  return static_cast<std::int32_t>(a - b);
}

std::string ns_string(double seconds) { return std::to_string(std::llround(std::ceil(seconds * 1e9 - 1e-6))); }

// Sets a stepgen parameter from the drive config and reads it back: one source for the rules.
// A timing (at_least) may come back longer: a stepgen rounds it up to its base period, and a
// longer pulse or gap still keeps the drive's minimum. Returns what HAL holds.
double set_and_check(const std::string& name, double value, const std::string& source, bool integer,
                     bool at_least = false) {
  std::ostringstream v;
  v.precision(12);
  if (integer) v << std::llround(value);
  else v << value;
  HalLink::set(name, v.str());
  const std::string got = HalLink::get(name);
  double g = NAN;
  try {
    g = integer ? static_cast<double>(std::stoll(got, nullptr, 0)) : std::stod(got);
  } catch (const std::exception&) {
  }
  const double want = std::stod(v.str());
  const bool ok = at_least ? g >= want : std::fabs(g - want) <= 1e-9 * std::max(1.0, std::fabs(g));
  if (!ok)
    throw BackendError("HAL " + name + " is " + got + ", expected " + (at_least ? ">= " : "") +
                       v.str() + " (" + source + "); another component or the .hal file sets it");
  return g;
}

}  // namespace

void HalServoConfig::validate() const {
  sampling.validate();
  require_in_range("hal/streamer", streamer, 0, 7);
  require_in_range("hal/sampler", sampler, 0, 7);
  require_in_range("hal/lead_time", lead_time, 2 * sampling.period, 0.9);
  require_positive("stop_deceleration", stop_deceleration);
  require_positive("hal max speed", max_speed);
  require_positive("hal max acceleration", max_accel);
  require_finite("home_position", home_position);
  require_in_range("hal/settle_time", settle_time, 0.0, 10.0);
  require_in_range("hal/stall_time", stall_time, 0.0, 60.0);
  drive.validate();
}

HalServoExecutor::HalServoExecutor(Clock& clock, HalServoConfig config)
    : clock_(clock), config_(std::move(config)) {
  config_.validate();
  if (clock_.simulated())
    throw InvalidArgument("clock", NAN, "the HAL backend runs on CLOCK_MONOTONIC only");
  if (!config_.session.empty()) {  // erfinv_hal's mark: the tag's last 38 characters (HAL names <= 47)
    const std::string& tag = config_.session;
    const std::string mark = "erfinv-s-" + tag.substr(tag.size() > 38 ? tag.size() - 38 : 0);
    if (!HalLink::has_signal(mark))
      throw BackendError("HAL session '" + tag + "' is not running (no signal " + mark +
                         "; scripts/erfinv_hal --session=" + tag + " starts it): HAL is not running, or another session is");
  }
  link_ = std::make_unique<HalLink>(config_.component, config_.streamer, config_.sampler);
  const std::int64_t want = std::llround(config_.sampling.period * 1e9);
  const std::int64_t have = HalLink::thread_period_ns(config_.servo_thread);
  if (have != want)
    throw BackendError("HAL thread " + config_.servo_thread + " has period " + std::to_string(have) +
                       " ns, expected " + std::to_string(want) + " ns (hal/servo_period)");
  if (!config_.estop_signal.empty()) HalLink::net(config_.estop_signal, config_.component + ".estop");
  const std::string& g = config_.stepgen;
  for (const char* pin : {"position-cmd", "position-fb", "counts", "enable"}) HalLink::get(g + "." + pin);
  const DriveConfig& d = config_.drive;
  const double steplen = set_and_check(g + ".steplen", std::stod(ns_string(d.step_pulse_width)),
                                       "step_pulse_width_us", true, true);
  const double stepspace = set_and_check(g + ".stepspace", std::stod(ns_string(d.min_pulse_width)),
                                         "min_pulse_width_us", true, true);
  set_and_check(g + ".dirsetup", std::stod(ns_string(d.dir_setup)), "dir_setup_us", true, true);
  set_and_check(g + ".dirhold", std::stod(ns_string(d.dir_hold)), "dir_hold_us", true, true);
  // The pulses HAL makes must allow the drive's top rate (the plans are checked against it).
  const double hal_rate = 1e9 / (steplen + stepspace);
  if (hal_rate < d.max_step_rate * (1 - 1e-9))
    throw BackendError("HAL " + g + " steplen " + number(steplen) + " + stepspace " + number(stepspace) +
                       " ns allow " + number(hal_rate) + " steps/s, below max_step_rate " +
                       number(d.max_step_rate) + " (a shorter base period, or lower max_step_rate)");
  set_and_check(g + ".position-scale", d.steps_per_mm * d.direction_polarity,
                "steps_per_mm x axis_direction", false);
  set_and_check(g + ".maxvel", config_.max_speed, "min(v_max, the drive's top speed)", false);
  set_and_check(g + ".maxaccel", config_.max_accel, "a_max", false);
  fb_origin_ = std::stod(HalLink::get(g + ".position-fb"));
  counts_origin_ = static_cast<std::int32_t>(std::stoll(HalLink::get(g + ".counts"), nullptr, 0));
  last_cmd_x_ = fb_origin_;
  // Hold where the stepgen is, disabled, until the driver enables.
  if (!link_->write({last_cmd_x_, false, false, next_tick_++}))
    throw BackendError("HAL stream streamer." + std::to_string(config_.streamer) + " is full");
}

bool HalServoExecutor::estop_pin() const { return link_->estop(); }

HalServoExecutor::~HalServoExecutor() {
  if (thread_.joinable()) {
    request_stop("driver shut down");
    thread_.join();
  }
}

void HalServoExecutor::check(const StageJob& job) const {
  check_interpolation_error(job.move().peak_acceleration(), config_.sampling);
}

void HalServoExecutor::clear_history() {
  std::lock_guard<PiMutex> lock(mutex_);
  faults_.clear();
  ticks_.clear();
  motion_.clear();
  max_following_error_ = 0;
}

void HalServoExecutor::start(std::shared_ptr<const StageJob> job, std::int64_t /*start_ns*/) {
  if (!job) throw std::logic_error("HalServoExecutor: no job");
  if (running_.load() || thread_.joinable()) throw std::logic_error("HalServoExecutor: a job is playing");
  check(*job);
  stop_requested_.store(false);
  running_.store(true);
  error_ = nullptr;
  thread_ = std::thread([this, job] {
    try {
      const RealtimeStatus rt = make_thread_realtime(config_.realtime);
      result_ = play(*job);
      result_.realtime = rt;
    } catch (...) {
      error_ = std::current_exception();
    }
    running_.store(false);
  });
}

ExecutionResult HalServoExecutor::wait() {
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  return result_;
}

void HalServoExecutor::request_stop(const std::string& reason) {
  {
    std::lock_guard<PiMutex> lock(mutex_);
    if (stop_reason_.empty() || !stop_requested_.load()) stop_reason_ = reason;
  }
  stop_requested_.store(true);
}

ExecutorProgress HalServoExecutor::progress() const {
  std::lock_guard<PiMutex> lock(mutex_);
  ExecutorProgress p = progress_;
  p.running = running_.load();
  return p;
}

void HalServoExecutor::set_enabled(bool on, std::int64_t /*now_ns*/) {
  if (running_.load()) throw std::logic_error("HalServoExecutor: enable changes only while idle");
  if (!link_->write({last_cmd_x_, false, on, next_tick_++}))
    throw BackendError("HAL stream streamer." + std::to_string(config_.streamer) +
                       " is full: is the servo thread running?");
  enabled_ = on;
}

double HalServoExecutor::stage_x_of_counts(std::int32_t counts) const {
  return config_.home_position + static_cast<double>(counts - counts_origin_) *
                                     config_.drive.direction_polarity / config_.drive.steps_per_mm;
}

std::int64_t HalServoExecutor::sample_time_ns(std::uint32_t sample) const {  // nominal grid
  return sample_offset_ns_ + static_cast<std::int64_t>(sample) * std::llround(config_.sampling.period * 1e9);
}

void HalServoExecutor::absorb(const HalFeedback& f, std::int64_t read_ns) {
  const std::int64_t T_ns = std::llround(config_.sampling.period * 1e9);
  // Sample n ran at offset + n T + (its cumulative lateness); it was read at or after that:
  // the lower envelope over reads is the offset, within the best read's latency.
  if (have_sample_ && f.sample == last_sample_ + 1 && f.period_ns > 0) late_ns_ += f.period_ns - T_ns;
  if (have_sample_ && f.sample != last_sample_ + 1) lost_samples_ += f.sample - last_sample_ - 1;
  const std::int64_t off = read_ns - static_cast<std::int64_t>(f.sample) * T_ns - late_ns_;
  if (!have_offset_ || off < sample_offset_ns_) sample_offset_ns_ = off;
  have_offset_ = true;
  last_sample_ = f.sample;
  have_sample_ = true;
}

ExecutionResult HalServoExecutor::play(const StageJob& job) {
  const Trajectory& move = job.move();
  const StepSchedule& sched = *job.schedule();
  const ServoSampling& S = config_.sampling;
  const double T = S.period;
  std::optional<ExposureWindow> exposure;
  TriggerConfig trig;
  trig.enabled = sched.has_trigger;
  trig.mode = TriggerConfig::Mode::kWidth;  // the schedule's edges already follow the trigger mode
  if (sched.has_trigger) exposure = ExposureWindow{sched.trigger_rise, sched.trigger_fall, 0.0};
  const ServoTimeline tl = servo_timeline(move, S, exposure, trig);
  const std::vector<ServoSample> plan = servo_samples(move, tl, S);

  ExecutionResult r;
  std::vector<HalCommand> stream;  // everything this job writes: the plan, then any ramp / hold
  stream.reserve(plan.size() + 64);
  const std::uint32_t first_tick = next_tick_;
  for (const ServoSample& s : plan)
    stream.push_back({hal_x(s.x), s.trigger, enabled_, static_cast<std::uint32_t>(first_tick + s.tick)});
  std::size_t plan_ticks = plan.size();  // stream[0, plan_ticks) is the plan
  const int lead_ticks = std::max(2, static_cast<int>(std::lround(config_.lead_time / T)));

  HalFeedback f;
  // Forget what the sampler queued while idle (its clock mapping stays).
  std::int32_t underruns = 0;
  bool prev_in_job = false;
  while (link_->read(&f)) absorb(f, clock_.now_ns());

  std::size_t written = 0;
  bool done_writing = false, stopping = false, underrun = false, stalled = false;
  bool first_seen = false, last_seen = false;
  std::int64_t s0 = 0;  // sampler sample of stream tick 0
  std::int64_t settle_until = 0, last_feedback_ns = clock_.now_ns();
  std::int64_t rise_sample = -1, fall_sample = -1, rise_late = 0, fall_late = 0, s0_late = 0;
  double rise_x = 0, fall_x = 0;
  std::int32_t last_counts = counts_origin_;
  bool have_counts = false;
  std::int64_t plan_counts = 0, ramp_counts = 0;
  struct Raw {
    std::uint32_t sample;
    std::int64_t late_ns;  // the tick's cumulative lateness: it ran at grid time + this
    double x;
  };
  std::vector<Raw> raw_motion;
  std::vector<Tick> ticks;
  std::vector<std::int64_t> lateness;  // ns per plan tick: how much later than T it ran
  std::int64_t last_k = -1;
  std::string fault;
  const auto stop_from = [&](std::size_t k_written, bool ramp) {
    // From the last written sample: a ramp at stop_deceleration (ramp) or hold there (underrun).
    stream.resize(k_written);
    plan_ticks = std::min(plan_ticks, k_written);
    const double x0 = k_written ? stream[k_written - 1].x : last_cmd_x_;
    double v = 0;
    if (ramp && k_written && k_written <= plan.size())
      v = move.state(plan[k_written - 1].t + S.position_lead).v;
    const double a = config_.stop_deceleration, t_stop = std::fabs(v) / a, sgn = v > 0 ? 1.0 : -1.0;
    std::uint32_t tick = first_tick + static_cast<std::uint32_t>(k_written);
    for (int j = 1; j * T < t_stop; ++j) {
      const double tau = j * T;
      stream.push_back({x0 + v * tau - sgn * a * tau * tau / 2, false, enabled_, tick++});
    }
    stream.push_back({x0 + v * t_stop / 2, false, enabled_, tick++});  // rest
  };

  while (true) {
    const std::int64_t now = clock_.now_ns();
    // Feedback: every tick the servo thread ran since the last look.
    bool got = false;
    while (link_->read(&f)) {
      got = true;
      absorb(f, clock_.now_ns());
      const std::int64_t k = tick_diff(f.tick, first_tick);
      // While idle the streamer counts an underrun every tick: only a count that moves between
      // two ticks of this job is one.
      if (prev_in_job && f.underruns != underruns && k >= 0 &&
          !(done_writing && k == static_cast<std::int64_t>(stream.size()) - 1) && !underrun) {
        underrun = true;
        fault = "stream underrun at tick " + std::to_string(k) + " (plan t " + number(tl.plan_time(k)) +
                " s): the writer fell behind; the stepgen held the last sample";
      }
      underruns = f.underruns;
      prev_in_job = k >= 0;
      if (k < 0) continue;
      const double x = stage_x_of_counts(f.counts);
      if (!first_seen) {
        first_seen = true;
        s0 = static_cast<std::int64_t>(f.sample) - k;
        s0_late = late_ns_;
      }
      if (have_counts) (static_cast<std::size_t>(k) < plan_ticks ? plan_counts : ramp_counts) += std::llabs(f.counts - last_counts);
      last_counts = f.counts;
      have_counts = true;
      raw_motion.push_back({f.sample, late_ns_, x});
      if (f.trigger && rise_sample < 0) rise_sample = f.sample, rise_x = x, rise_late = late_ns_;
      if (!f.trigger && rise_sample >= 0 && fall_sample < 0) fall_sample = f.sample, fall_x = x, fall_late = late_ns_;
      Tick t;
      t.t = tl.plan_time(0) + static_cast<double>(static_cast<std::int64_t>(f.sample) - s0) * T;
      t.x = x;
      t.x_cmd = f.x_cmd - fb_origin_ + config_.home_position;
      t.stream_tick = k;
      t.fresh = k != last_k;
      t.trigger = f.trigger;
      t.ramp = static_cast<std::size_t>(k) >= plan_ticks || !t.fresh;
      t.x_plan = t.ramp ? x : move.state(tl.plan_time(static_cast<std::size_t>(k))).x;
      t.period = f.period_ns * 1e-9;
      last_k = k;
      if (t.fresh && !t.ramp) {
        lateness.push_back(std::max<std::int64_t>(0, f.period_ns - std::llround(T * 1e9)));
      }
      ticks.push_back(t);
      {
        std::lock_guard<PiMutex> lock(mutex_);
        if (!t.ramp) max_following_error_ = std::max(max_following_error_, std::fabs(t.x - t.x_plan));
        progress_.fraction = static_cast<double>(std::min<std::size_t>(k + 1, plan_ticks)) /
                             static_cast<double>(std::max<std::size_t>(1, plan.size()));
        progress_.t = t.t;
        progress_.position = x;
        progress_.velocity = move.state(t.t).v;
        progress_.count = (f.counts - counts_origin_) * config_.drive.direction_polarity;
      }
      if (done_writing && k == static_cast<std::int64_t>(stream.size()) - 1 && !last_seen) {
        last_seen = true;
        settle_until = now + static_cast<std::int64_t>(config_.settle_time * 1e9);
      }
    }
    if (got) last_feedback_ns = now;
    if (now - last_feedback_ns > 1000000000LL) {
      r.backend_failed = true;
      fault = "no feedback from HAL sampler." + std::to_string(config_.sampler) +
              " for 1 s: is the servo thread running?";
      break;
    }
    if (last_seen && now >= settle_until) break;

    // The end of the plan: a stop request or an underrun replaces what is not yet written.
    if (!done_writing && !stopping && (underrun || stop_requested_.load())) {
      stopping = true;
      stop_from(written, !underrun);
    }
    // Fill ahead; a full FIFO is left for the next round (never blocks).
    if (config_.stall_at_tick >= 0 && !stalled && written == static_cast<std::size_t>(config_.stall_at_tick)) {
      stalled = true;
      std::this_thread::sleep_for(std::chrono::duration<double>(config_.stall_time));
      continue;
    }
    while (!done_writing && written < stream.size() && link_->depth() < lead_ticks) {
      if (!link_->write(stream[written])) break;
      last_cmd_x_ = stream[written].x;
      ++written;
    }
    if (written == stream.size() && !done_writing && (stopping || written >= plan_ticks)) done_writing = true;
    std::this_thread::sleep_for(std::chrono::duration<double>(T / 2));
  }
  next_tick_ = first_tick + static_cast<std::uint32_t>(stream.size()) + 1;

  // The result, on the driver's clock (the tick mapping as best known now).
  std::lock_guard<PiMutex> lock(mutex_);
  const std::int64_t T_ns = std::llround(T * 1e9);
  r.start_ns = sample_offset_ns_ + s0 * T_ns + s0_late + std::llround(tl.shift * 1e9);
  for (const Raw& m : raw_motion) motion_.push_back({sample_time_ns(m.sample) + m.late_ns, m.x});
  ticks_ = std::move(ticks);
  r.stopped = stopping && !underrun && !r.backend_failed;
  r.aborted = underrun;
  r.completed = !stopping && !r.backend_failed && last_seen;
  r.valid = r.completed;
  if (underrun || r.backend_failed) faults_.push_back(fault);
  if (r.stopped) r.reason = "stop requested: " + stop_reason_;
  else if (!fault.empty()) r.reason = fault;
  if (lost_samples_) faults_.push_back("HAL feedback: " + std::to_string(lost_samples_) + " sampler samples lost (sampler overrun)");
  underruns_total_ += underrun ? 1 : 0;
  r.stats = lateness_stats(std::move(lateness), 100.0);  // servo ticks later than T
  r.steps_played = static_cast<std::size_t>(plan_counts);
  r.ramp_steps = static_cast<std::size_t>(ramp_counts);
  r.final_count = (last_counts - counts_origin_) * config_.drive.direction_polarity;
  r.final_position = stage_x_of_counts(last_counts);
  if (rise_sample >= 0) r.trigger_rise_ns = sample_time_ns(rise_sample) + rise_late, r.trigger_rise_x = rise_x;
  if (fall_sample >= 0) r.trigger_fall_ns = sample_time_ns(fall_sample) + fall_late, r.trigger_fall_x = fall_x;
  std::ostringstream d;
  d << "servo ticks (lateness above), HAL T " << T * 1e3 << " ms, " << plan.size() << " ticks, plan shifted " << tl.shift * 1e6
    << " us to put the exposure on tick " << tl.trigger_begin << ", following error max "
    << max_following_error_ << " mm (" << max_following_error_ * config_.drive.steps_per_mm << " steps)";
  r.detail = d.str();
  progress_.running = false;
  if (!config_.tick_log.empty()) {
    try {
      write_ticks_csv(config_.tick_log, ticks_);
    } catch (const std::exception& e) {
      faults_.push_back(std::string("tick log: ") + e.what());
    }
  }
  return r;
}

void HalServoExecutor::write_ticks_csv(const std::string& path, const std::vector<Tick>& ticks) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) throw InvalidArgument("hal/tick_log", path, "must be a file path that can be written");
  std::fprintf(out, "tick,t_s,period_s,stream_tick,fresh,ramp,trigger,x_cmd_mm,x_mm,x_plan_mm\n");
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    const Tick& t = ticks[k];
    std::fprintf(out, "%zu,%.9f,%.9f,%lld,%d,%d,%d,%.9f,%.9f,%.9f\n", k, t.t, t.period, t.stream_tick, t.fresh,
                 t.ramp, t.trigger, t.x_cmd, t.x, t.x_plan);
  }
  if (std::fclose(out) != 0) throw InvalidArgument("hal/tick_log", path, "must be a file path that can be written");
}

std::vector<MotionSample> HalServoExecutor::executed_motion(const StageJob& job, const ExecutionResult& r) const {
  std::lock_guard<PiMutex> lock(mutex_);
  if (!motion_.empty()) return motion_;
  // Nothing played: at rest where the job starts.
  return {{r.start_ns, job.move().state(job.move().t_begin()).x}};
}

std::vector<std::string> HalServoExecutor::faults() const {
  std::lock_guard<PiMutex> lock(mutex_);
  return faults_;
}

std::vector<HalServoExecutor::Tick> HalServoExecutor::ticks() const {
  std::lock_guard<PiMutex> lock(mutex_);
  return ticks_;
}

std::vector<std::pair<std::string, std::string>> HalServoExecutor::status() const {
  std::lock_guard<PiMutex> lock(mutex_);
  return {{"hal_component", config_.component},
          {"hal_servo_period_s", number(config_.sampling.period)},
          {"hal_lead_time_s", number(config_.lead_time)},
          {"hal_stream_depth", std::to_string(link_->depth()) + " / " + std::to_string(link_->capacity())},
          {"hal_underrun_moves", std::to_string(underruns_total_)},
          {"hal_feedback_lost_samples", std::to_string(lost_samples_)},
          {"hal_following_error_max_mm", number(max_following_error_)}};
}

}  // namespace erfinv_stage
