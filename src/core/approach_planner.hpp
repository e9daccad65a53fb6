// The segments outside the exposure window: from rest at x0 up to the entry state
// (x_eps - gamma, v_e), and from the exit state (x_eps + gamma, v_e) down to rest at xf.
//
// Policy (documented in README):
//  - a_max given: the speed change takes the least time the limits allow (constant a_max, or a
//    jerk-limited S-curve with j_max: jerk up, constant a_max, jerk down), and the rest of the
//    distance is cruised at v_e. The speed never exceeds v_e outside the window.
//  - no a_max: the speed change uses the whole available distance D evenly: constant
//    acceleration v_e^2 / (2 D), or with j_max a jerk-limited triangular S-curve whose jerk
//    v_e^3 / D^2 spreads the change over D (infeasible when that exceeds j_max).
// Every segment starts and ends with zero acceleration except the constant-acceleration ones.
#pragma once

#include <memory>
#include <vector>

#include "erfinv_stage/core/trajectory.hpp"

namespace erfinv_stage {

struct ApproachLimits {
  double a_max = 0;  // mm/s^2, 0 = none
  double j_max = 0;  // mm/s^3, 0 = none
};

// Distance (mm) the chosen policy needs to change speed between rest and v over an available
// distance D (the no-a_max policy always needs exactly D, or more when j_max forbids it).
double speed_change_distance(double v, double available, const ApproachLimits& limits);

// The largest v whose speed change from rest fits in `available` mm (infinity when no limit
// applies).
double largest_speed_for_distance(double available, const ApproachLimits& limits);

using SegmentList = std::vector<std::shared_ptr<const TrajectorySegment>>;

// Appends segments that go from rest at (t, x) to speed v after `distance` mm; returns the end
// state. Throws InvalidArgument (parameter entry_speed) when the distance is too short.
TrajectoryState append_approach(SegmentList& out, double t, double x, double v, double distance,
                                const ApproachLimits& limits);
// Appends segments from speed v at (t, x) to rest after `distance` mm (the mirror image).
TrajectoryState append_exit(SegmentList& out, double t, double x, double v, double distance,
                            const ApproachLimits& limits);
// Constant speed v > 0 over `distance` mm (nothing when the distance is ~0).
TrajectoryState append_cruise(SegmentList& out, double t, double x, double v, double distance);

}  // namespace erfinv_stage
