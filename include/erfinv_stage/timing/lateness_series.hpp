// Per-edge lateness of one execution on plan time, for plots (the stage driver's ~lateness, the
// Capture Monitor's lateness plot). The statistics (p50, p99, max) come from the executor's
// LatenessStats over every edge; the points are decimated to a cap so that a long move does not
// make a message of megabytes: consecutive edges are grouped into at most `max_points` runs and
// each run is shown by its latest edge, so every spike (the maximum among them) survives.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "erfinv_stage/timing/lateness_stats.hpp"
#include "erfinv_stage/timing/plan_clock.hpp"
#include "erfinv_stage/timing/step_executor.hpp"

namespace erfinv_stage {

struct LatenessSeries {
  std::vector<double> t;            // s, plan time of each shown edge's deadline, in play order
  std::vector<double> lateness_us;  // us, actual - scheduled; early edges as 0 (LatenessStats)
  std::size_t edges_per_point = 1;  // edges in each run (the last run may hold fewer)
  LatenessStats stats;              // over every edge played (plan and stop ramp)
  double abort_lateness_us = 0;     // the executor's abort bound; 0: never aborts
};

// Every edge of `result` (plan and stop ramp, in the order played; not the idle levels set
// before t_begin) on `clock`'s plan time.
// Throws InvalidArgument when max_points < 1.
LatenessSeries lateness_series(const ExecutionResult& result, const PlanClock& clock,
                               std::size_t max_points, double abort_lateness_us);

}  // namespace erfinv_stage
