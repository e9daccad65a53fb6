// A positioning move: rest at `from` to rest at `to` (either direction), trapezoidal at a_max
// with cruise at v (triangular when the distance is too short to reach v). No exposure; used
// to bring the carriage to a capture's x0 or home.
#pragma once

#include "erfinv_stage/core/trajectory.hpp"

namespace erfinv_stage {

// Throws InvalidArgument when a value is not finite, v or a_max is not > 0, or from/to lie
// outside [travel_min, travel_max]. A zero-length move is a single rest of zero duration.
Trajectory plan_positioning_move(double from, double to, double v, double a_max, double t0,
                                 double travel_min, double travel_max);

}  // namespace erfinv_stage
