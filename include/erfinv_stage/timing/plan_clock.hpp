// Plan time <-> executor clock time for one execution: plan time t_begin (the schedule's start)
// is clock time start_ns. The one mapping the executor plays by and the stage driver reports
// by (executed samples, trigger edges, feedback).
#pragma once

#include <cmath>
#include <cstdint>

namespace erfinv_stage {

struct PlanClock {
  std::int64_t start_ns = 0;  // clock time of plan time t_begin
  double t_begin = 0;         // s

  double plan_time(std::int64_t clock_ns) const {
    return t_begin + static_cast<double>(clock_ns - start_ns) * 1e-9;
  }
  std::int64_t clock_ns(double plan_time) const {
    return start_ns + std::llround((plan_time - t_begin) * 1e9);
  }
};

}  // namespace erfinv_stage
