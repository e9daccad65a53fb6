// A move as a servo-rate stream: one sample per servo period T (position, trigger), as a
// hard-timed engine plays it (LinuxCNC HAL: streamer -> stepgen, one sample per servo tick).
//
// Ticks are t0 + k T on the stream's own axis, tick 0 at the move's start. The plan is shifted
// later by s in [0, T) so that its exposure start falls on a tick: sample k is the plan at plan
// time t_k = t_begin - s + k T (closed form in the erfinv window: Trajectory::state), taken
// `position_lead` later to make up for the follower's lag (docs/MATH.md §6.1). The trigger is high
// on the ticks whose t_k lie in [exposure start, exposure end) (edge mode: the pulse width).
//
// Between samples the follower moves on a straight line: the chord of x(t) over T misses x(t)
// by at most a T^2 / 8 (|x''| <= a). check_interpolation_error() refuses a plan whose peak
// acceleration makes that exceed the bound, naming the error and bound in mm and px and the
// largest T that works.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "erfinv_stage/core/exposure_window.hpp"
#include "erfinv_stage/core/trajectory.hpp"
#include "erfinv_stage/timing/step_schedule.hpp"

namespace erfinv_stage {

// LinuxCNC's software stepgen in position mode follows its command 1.5 servo periods late (its
// position loop aims at where the command was 1.5 periods ago; measured on config/hal/sim.hal,
// docs/MATH.md §6.1). The default lead of the HAL backend and of erfinv_plan --hal-samples.
constexpr double kStepgenLagPeriods = 1.5;

struct ServoSampling {
  double period = 0.001;         // s, T: the servo thread's period
  double position_lead = 0.0;    // s: sample k is the plan at t_k + lead (the follower's lag)
  double max_interpolation_error_px = 0.05;  // the bound on a T^2 / 8, px
  double px_per_mm = 8.0;        // magnification the bound is given in
  double max_interpolation_error() const { return max_interpolation_error_px / px_per_mm; }  // mm
  // Throws InvalidArgument naming the first bad field.
  void validate() const;
};

// The chord error bound a T^2 / 8 (mm) for peak |acceleration| a (mm/s^2) and period T (s).
double interpolation_error_bound(double peak_accel, double period);
// The largest T with a T^2 / 8 <= bound (mm): sqrt(8 bound / a); infinite when a = 0.
double max_servo_period(double peak_accel, double bound);
// Throws InvalidArgument (parameter "servo period") unless a T^2 / 8 <= the bound.
void check_interpolation_error(double peak_accel, const ServoSampling& sampling);

struct ServoTimeline {
  double period = 0;          // s
  double t_begin = 0;         // s, plan time of the move's start (the stream's tick 0, unshifted)
  double shift = 0;           // s in [0, T): the plan plays this much later than tick 0
  std::size_t ticks = 0;      // samples, from tick 0 to the first tick at or after the move's end
  bool has_trigger = false;
  std::size_t trigger_begin = 0, trigger_end = 0;  // ticks [begin, end) with the trigger high

  double plan_time(std::size_t k) const {  // t_k
    return t_begin - shift + static_cast<double>(k) * period;
  }
  // s, the stream's time (tick k at k T) of a plan time: plan time + shift - t_begin.
  double stream_time(double plan_time) const { return plan_time + shift - t_begin; }
  // The tick-aligned exposure, on plan time: rise at t_k of trigger_begin, fall at trigger_end.
  double exposure_start() const { return plan_time(trigger_begin); }
  double exposure_end() const { return plan_time(trigger_end); }
};

// Where the ticks of `move` fall: aligned on exposure->start when the trigger is enabled and an
// exposure is given, else on the move's start (shift 0). Throws InvalidArgument for a bad
// sampling or an exposure outside the move.
ServoTimeline servo_timeline(const Trajectory& move, const ServoSampling& sampling,
                             const std::optional<ExposureWindow>& exposure = std::nullopt,
                             const TriggerConfig& trigger = TriggerConfig{});

struct ServoSample {
  std::size_t tick = 0;
  double t = 0;   // s, plan time t_k
  double x = 0;   // mm, the plan at t_k + position_lead
  bool trigger = false;
};

// Every sample of the timeline, tick 0 .. ticks - 1.
std::vector<ServoSample> servo_samples(const Trajectory& move, const ServoTimeline& timeline,
                                       const ServoSampling& sampling);

// The largest distance between x(t) and the straight line through consecutive samples (the
// follower's path), over every interval, evaluated `per_interval` times inside each (mm).
double max_chord_error(const Trajectory& move, const ServoTimeline& timeline,
                       const ServoSampling& sampling, int per_interval = 16);

// erfinv_plan --hal-samples: header `tick,t_s,x_mm,trigger`, t_s = t_k - t0 (the sample's plan
// time relative to t0: k T - shift when the move starts at t0), one row per tick. Throws
// InvalidArgument when the file cannot be written.
void write_servo_samples_csv(std::ostream& out, const std::vector<ServoSample>& samples, double t0);
void write_servo_samples_csv(const std::string& path, const std::vector<ServoSample>& samples, double t0);

}  // namespace erfinv_stage
