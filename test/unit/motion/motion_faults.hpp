// The lab plan of the tests and a stage that executes it with the mock stage's faults:
// lag, steps_per_mm scale error about the start of the move, and missed steps (a jump).
#pragma once

#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/trajectory.hpp"

namespace erfinv_stage {
namespace test {

// docs/MATH.md §2 Table I with gamma = 3, v_e = 50 on a stage with the lab's limits.
inline CapturePlan lab_plan() {
  CaptureRequest r;
  r.profile.name = "erfinv";
  r.profile.tau = 0.5;
  r.profile.gamma = 3.0;
  r.profile.entry_speed = 50.0;
  r.x0 = 0;
  r.xf = 120;
  r.x_eps = 60;
  r.limits.v_max = 250;
  r.limits.a_max = 20000;
  return plan_capture(r);
}

struct FaultyMotion {
  explicit FaultyMotion(const Trajectory& c) : commanded(c), pivot(c.state(c.t_begin()).x) {}
  const Trajectory& commanded;
  double pivot;
  double lag = 0, scale = 1, jump_t = 1e9, jump = 0;
  double x(double t) const {
    return pivot + scale * (commanded.state(t - lag).x - pivot) + (t >= jump_t ? jump : 0.0);
  }
  std::vector<double> xs(const std::vector<double>& t) const {
    std::vector<double> out;
    for (double v : t) out.push_back(x(v));
    return out;
  }
};

inline std::vector<double> times(double t0, double t1, double dt) {
  std::vector<double> t;
  for (double v = t0; v < t1; v += dt) t.push_back(v);
  t.push_back(t1);
  return t;
}

}  // namespace test
}  // namespace erfinv_stage
