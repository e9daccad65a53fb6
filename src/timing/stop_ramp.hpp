// Bringing a moving carriage to rest within the limits: constant deceleration from the current
// state, as a step schedule that continues the motor count.
#pragma once

#include <cstdint>

#include "erfinv_stage/timing/step_schedule.hpp"

namespace erfinv_stage {

// From speed v0 (mm/s, signed) at motor count `count` (on the grid drive.grid(x_origin))
// at time t_start, decelerate at `deceleration` (mm/s^2, > 0) to rest. The steps are the exact
// grid crossings of that ramp (a PolynomialSegment). |v0| beyond the drive's top speed is an
// InvalidArgument: such a state cannot come from a validated schedule.
StepSchedule stop_ramp_schedule(const DriveConfig& drive, double x_origin, std::int64_t count,
                                double t_start, double v0, double deceleration);

}  // namespace erfinv_stage
