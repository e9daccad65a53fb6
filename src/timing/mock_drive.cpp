#include "erfinv_stage/timing/mock_drive.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {
constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min() / 4;
// The drive's input filter resolves edges to about a nanosecond; do not fail on rounding.
constexpr std::int64_t kSlackNs = 1;
std::int64_t to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
}  // namespace

MockDrive::MockDrive(MockDriveConfig config) : config_(std::move(config)) {
  config_.drive.validate();
  require_finite("home_position", config_.home_position);
  truth_ = StepGrid{config_.home_position, config_.drive.steps_per_mm};
  set_faults(config_.faults);
  for (auto& t : last_edge_) t = kNever;
}

void MockDrive::set_faults(const MockFaults& f) {
  require_non_negative("torque_accel_limit", f.torque_accel_limit);
  require_finite("lag", f.lag);
  require_in_range("scale_error", f.scale_error, -0.5, 0.5);
  require_non_negative("trigger_latency", f.trigger_latency);
  require_in_range("hiccup_us", f.hiccup_us, 0.0, 1e7);
  require_non_negative("missed_steps", static_cast<double>(f.missed_steps));
  require_non_negative("missed_steps_after", static_cast<double>(f.missed_steps_after));
  std::lock_guard<PiMutex> lock(mutex_);
  // The driver sets the faults again at every goal: the hiccups left count down across goals
  // until the hiccup settings themselves change.
  const MockFaults& old = config_.faults;
  const bool same_hiccup = old.hiccup_us == f.hiccup_us && old.hiccup_moves == f.hiccup_moves &&
                           old.hiccup_after_edges == f.hiccup_after_edges;
  const bool first = !faults_set_;
  faults_set_ = true;
  config_.faults = f;
  if (first || !same_hiccup) hiccups_left_ = f.hiccup_us > 0 ? f.hiccup_moves : 0;
  // The true grid from where the carriage is now: a new scale error applies to later steps only.
  truth_ = StepGrid{truth_.position(true_count_), config_.drive.steps_per_mm * (1.0 + f.scale_error)};
  true_count_ = 0;
}

void MockDrive::prepare(const StepSchedule& schedule) {
  std::lock_guard<PiMutex> lock(mutex_);
  // Touch the room now (as the executor does with its record): no page fault while stepping.
  const std::size_t size = motion_.size();
  motion_.resize(size + schedule.size() + 1024);
  motion_.resize(size);
}

void MockDrive::home() {
  std::lock_guard<PiMutex> lock(mutex_);
  truth_.x_origin = config_.home_position;
  true_count_ = 0;
  c_ = MockDriveCounters{};
  motion_.clear();
  exposures_.clear();
  disconnected_ = false;
  have_step_ = have_prev_step_ = pending_step_ = false;
}

void MockDrive::clear_history() {
  std::lock_guard<PiMutex> lock(mutex_);
  c_ = MockDriveCounters{};
  motion_.clear();
  exposures_.clear();
}

void MockDrive::take_step_locked(std::int64_t t_ns) {
  const int dir = (level_[static_cast<int>(DriveLine::kDir)] ? 1 : -1) * config_.drive.direction_polarity;
  true_count_ += dir;
  ++c_.steps_taken;
  pending_step_ = true;
  motion_.push_back({t_ns + to_ns(config_.faults.lag), truth_.position(true_count_)});
}

// A step the drive registered but whose pulse turned out unusable: take it back.
void MockDrive::lose_step_locked() {
  if (!pending_step_) return;
  pending_step_ = false;
  const int dir = (level_[static_cast<int>(DriveLine::kDir)] ? 1 : -1) * config_.drive.direction_polarity;
  true_count_ -= dir;
  --c_.steps_taken;
  ++c_.steps_lost;
  if (!motion_.empty()) motion_.pop_back();
}

void MockDrive::write(DriveLine line, bool active, std::int64_t t) {
  std::unique_lock<PiMutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    const auto t0 = std::chrono::steady_clock::now();
    lock.lock();
    ++c_.lock_waits;
    c_.lock_wait_max_ns = std::max<std::int64_t>(
        c_.lock_wait_max_ns, std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::steady_clock::now() - t0).count());
  }
  const MockFaults& f = config_.faults;
  const DriveConfig& d = config_.drive;
  if (!disconnected_ && f.disconnect_after_edges >= 0 &&
      c_.edges >= static_cast<std::uint64_t>(f.disconnect_after_edges))
    disconnected_ = true;
  if (disconnected_)
    throw BackendError("mock drive disconnected after " + std::to_string(c_.edges) + " edges");
  ++c_.edges;
  if (hiccups_left_ > 0 && c_.edges == static_cast<std::uint64_t>(f.hiccup_after_edges)) {
    --hiccups_left_;
    std::this_thread::sleep_for(std::chrono::duration<double, std::micro>(f.hiccup_us));
  }
  if (motion_.empty()) motion_.push_back({t + to_ns(f.lag), truth_.position(true_count_)});
  const int i = static_cast<int>(line);
  const bool changed = level_[i] != active;
  const std::int64_t since_edge = t - last_edge_[i];

  switch (line) {
    case DriveLine::kEnable:
      break;
    case DriveLine::kTrigger:
      if (changed && active) exposures_.push_back({t + to_ns(f.trigger_latency), -1, t, -1});
      if (changed && !active && !exposures_.empty() && exposures_.back().end_ns < 0) {
        exposures_.back().end_ns = t + to_ns(f.trigger_latency);
        exposures_.back().fall_ns = t;
      }
      break;
    case DriveLine::kDir:
      if (changed) {
        // DIR moved while the drive was still latching the last step: that step may go either
        // way; a real drive loses it.
        if (have_step_ && t - last_step_on_ + kSlackNs < to_ns(d.dir_hold)) {
          ++c_.dir_hold_violations;
          lose_step_locked();
        }
        pending_step_ = false;
      }
      break;
    case DriveLine::kStep:
      if (changed && active) {
        ++c_.steps_received;
        const int dir = (level_[static_cast<int>(DriveLine::kDir)] ? 1 : -1) * d.direction_polarity;
        bool lost = false;
        if (since_edge + kSlackNs < to_ns(d.min_pulse_width)) {
          ++c_.pulse_width_violations;  // inactive time too short
          lost = true;
        }
        if (have_step_ && t - last_step_on_ + kSlackNs < to_ns(1.0 / d.max_step_rate)) {
          ++c_.step_rate_violations;
          lost = true;
        }
        if (t - last_edge_[static_cast<int>(DriveLine::kDir)] + kSlackNs < to_ns(d.dir_setup)) {
          ++c_.dir_setup_violations;
          lost = true;
        }
        if (!level_[static_cast<int>(DriveLine::kEnable)]) {
          ++c_.steps_while_disabled;
          lost = true;
        }
        // Commanded speed and acceleration from the last three step edges (what the rotor is
        // asked to follow), whether or not it follows.
        double v = 0;
        if (have_step_ && t > last_step_on_) v = dir * d.step_mm() / ((t - last_step_on_) * 1e-9);
        if (!lost && f.torque_accel_limit > 0 && have_prev_step_ && t > prev_step_on_) {
          const double a = (v - last_step_velocity_) / ((t - prev_step_on_) * 0.5e-9);
          if (std::fabs(a) > f.torque_accel_limit) {
            ++c_.torque_misses;
            lost = true;
          }
        }
        if (!lost && f.stall_after_steps >= 0 &&
            c_.steps_taken >= static_cast<std::uint64_t>(f.stall_after_steps)) {
          ++c_.stall_misses;
          lost = true;
        }
        if (!lost && f.missed_steps > 0 &&
            c_.steps_received > static_cast<std::uint64_t>(f.missed_steps_after) &&
            c_.steps_received <= static_cast<std::uint64_t>(f.missed_steps_after + f.missed_steps)) {
          ++c_.injected_misses;
          lost = true;
        }
        prev_step_on_ = last_step_on_;
        have_prev_step_ = have_step_;
        last_step_on_ = t;
        have_step_ = true;
        last_step_velocity_ = v;
        if (lost) {
          ++c_.steps_lost;
          pending_step_ = false;
        } else {
          take_step_locked(t);
        }
      } else if (changed && !active) {
        if (since_edge + kSlackNs < to_ns(d.min_pulse_width)) {
          ++c_.pulse_width_violations;  // active pulse too short to register
          lose_step_locked();
        }
      }
      break;
  }
  level_[i] = active;
  if (changed) last_edge_[i] = t;  // rewriting a level is no edge
}

bool MockDrive::ground_truth(std::vector<MotionSample>* motion) const {
  std::lock_guard<PiMutex> lock(mutex_);
  if (motion) *motion = motion_;
  return true;
}

bool MockDrive::ground_truth_since(std::size_t from, std::vector<MotionSample>* out,
                                   std::size_t* recorded) const {
  std::lock_guard<PiMutex> lock(mutex_);
  if (out && from < motion_.size()) out->insert(out->end(), motion_.begin() + static_cast<std::ptrdiff_t>(from), motion_.end());
  *recorded = motion_.size();
  return true;
}

std::uint64_t MockDrive::rule_violations() const {
  std::lock_guard<PiMutex> lock(mutex_);
  return c_.rule_violations();
}

std::vector<std::string> MockDrive::faults() const {
  std::lock_guard<PiMutex> lock(mutex_);
  std::vector<std::string> out;
  const auto n = [](std::uint64_t v) { return std::to_string(v); };
  if (c_.pulse_width_violations) out.push_back(n(c_.pulse_width_violations) + " STEP pulse-width violations (steps lost)");
  if (c_.step_rate_violations) out.push_back(n(c_.step_rate_violations) + " step-rate violations (steps lost)");
  if (c_.dir_setup_violations) out.push_back(n(c_.dir_setup_violations) + " DIR setup violations (steps lost)");
  if (c_.dir_hold_violations) out.push_back(n(c_.dir_hold_violations) + " DIR hold violations (steps lost)");
  if (c_.steps_while_disabled) out.push_back(n(c_.steps_while_disabled) + " steps while the drive was disabled (ignored)");
  if (c_.torque_misses) out.push_back(n(c_.torque_misses) + " steps missed above the torque limit " + number(config_.faults.torque_accel_limit) + " mm/s^2");
  if (c_.stall_misses) out.push_back("stalled after " + n(c_.steps_taken) + " steps (" + n(c_.stall_misses) + " steps lost)");
  if (c_.injected_misses) out.push_back(n(c_.injected_misses) + " steps missed (injected)");
  if (disconnected_) out.push_back("drive disconnected after " + n(c_.edges) + " edges");
  if (c_.lock_wait_max_ns > 50000)
    out.push_back("the step thread waited for the mock's lock " + n(c_.lock_waits) + " times, max " +
                  number(c_.lock_wait_max_ns * 1e-3) + " us");
  const MockFaults& f = config_.faults;
  if (f.lag != 0) out.push_back("injected lag " + number(f.lag) + " s");
  if (f.scale_error != 0) out.push_back("injected steps_per_mm scale error " + number(f.scale_error));
  if (f.trigger_latency != 0) out.push_back("injected trigger latency " + number(f.trigger_latency) + " s");
  return out;
}

double MockDrive::position() const {
  std::lock_guard<PiMutex> lock(mutex_);
  return truth_.position(true_count_);
}
bool MockDrive::enabled() const {
  std::lock_guard<PiMutex> lock(mutex_);
  return level_[static_cast<int>(DriveLine::kEnable)];
}
bool MockDrive::disconnected() const {
  std::lock_guard<PiMutex> lock(mutex_);
  return disconnected_;
}
MockDriveCounters MockDrive::counters() const {
  std::lock_guard<PiMutex> lock(mutex_);
  return c_;
}
std::vector<MockExposure> MockDrive::exposures() const {
  std::lock_guard<PiMutex> lock(mutex_);
  return exposures_;
}

}  // namespace erfinv_stage
