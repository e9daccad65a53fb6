// The positions a stepper carriage can hold: motor count n is at x_origin + n / steps_per_mm.
// The one conversion between motor counts and millimetres (step schedule, stop ramp, executor,
// mock drive, stage driver), and the one step tolerance: a position within half a step of a grid
// point is that grid point (a plan's start against the carriage, "already there").
#pragma once

#include <cmath>
#include <cstdint>

namespace erfinv_stage {

struct StepGrid {
  double x_origin = 0;         // mm, position of motor count 0
  double steps_per_mm = 160;   // > 0

  double step_mm() const { return 1.0 / steps_per_mm; }
  double position(std::int64_t count) const {
    return x_origin + static_cast<double>(count) / steps_per_mm;
  }
  // Half a step, plus 1 nm for rounding: the tolerance of at().
  double half_step() const { return 0.5 / steps_per_mm + kRounding; }
  // True when x is within half a step of motor count `count`.
  bool at(double x, std::int64_t count) const { return std::fabs(x - position(count)) <= half_step(); }

  static constexpr double kRounding = 1e-9;  // mm
};

}  // namespace erfinv_stage
