// The electrical and mechanical facts of a STEP/DIR drive (Applied Motion STR4) that the step
// schedule must respect. Times in s, distances in mm.
#pragma once

#include "erfinv_stage/timing/step_grid.hpp"

namespace erfinv_stage {

// The step engine's clock: whole nanoseconds from the move's start, held in an int64 and in a
// double, so exact up to 2^53 ns (104 days). Every step time, and every drive timing, must lie
// within that span; compress_steps' ticks within 2^53 ticks.
constexpr double kMaxExactTicks = 9007199254740992.0;      // 2^53
constexpr double kMaxScheduleSpan = kMaxExactTicks * 1e-9;  // s

struct DriveConfig {
  // Steps per mm of carriage travel = motor steps/rev x microsteps / lead (mm/rev).
  double steps_per_mm = 160.0;  // 200 x 4 / 5 mm
  // +1: DIR active moves the carriage towards +x; -1: the axis is mounted the other way.
  int direction_polarity = 1;
  // Shortest STEP pulse (active and inactive) the drive registers. The STR4 manual allows
  // much less (its inputs take 2 MHz); 2.5 us leaves room for a userspace GPIO edge.
  double min_pulse_width = 2.5e-6;
  // Width of the STEP pulses the schedule generates (>= min_pulse_width).
  double step_pulse_width = 5e-6;
  // DIR must be stable this long before a STEP active edge (setup) and after it (hold).
  double dir_setup = 5e-6;
  double dir_hold = 5e-6;
  // Highest step rate the drive (and the backend's timing) can hold, steps/s.
  double max_step_rate = 20000.0;

  static DriveConfig from_motor(double motor_steps_per_rev, double microsteps, double lead_mm);

  double step_mm() const { return grid(0.0).step_mm(); }
  // The motor counts of this drive, count 0 at x_origin.
  StepGrid grid(double x_origin) const { return StepGrid{x_origin, steps_per_mm}; }
  // The shortest time between two STEP active edges: the rate limit, and room for one pulse
  // plus the shortest inactive time.
  double min_step_interval() const;
  // The largest carriage speed the drive allows, mm/s.
  double max_speed() const { return 1.0 / (min_step_interval() * steps_per_mm); }

  // Throws InvalidArgument naming the first bad field (timings within kMaxScheduleSpan).
  void validate() const;
};

}  // namespace erfinv_stage
