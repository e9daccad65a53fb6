// The difference of two sampled trajectories of one capture on their common time base (plan
// time): a - b at a's sample times inside b's span, b interpolated by cubic Hermite on its
// positions and velocities (exact for the plan's cubic pieces where its samples are dense).
#pragma once

#include <vector>

#include "erfinv_stage/core/trajectory.hpp"
#include "erfinv_stage/monitor/monitor_plots.hpp"

namespace erfinv_stage {

// x: t [s]; y: (a.x - b.x) * scale (scale 1000: um from mm). Empty when either is. Throws
// InvalidArgument when b's times do not increase.
Curve position_difference(const std::vector<TrajectoryState>& a,
                          const std::vector<TrajectoryState>& b, double scale);

// The same against b's exact (analytic) motion, at a's sample times inside [t_begin, t_end]:
// no interpolation error where the plan's pieces join.
Curve position_difference(const std::vector<TrajectoryState>& a, const Trajectory& b, double scale);

}  // namespace erfinv_stage
