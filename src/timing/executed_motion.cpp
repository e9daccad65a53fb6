#include "erfinv_stage/timing/executed_motion.hpp"

#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/finite_difference.hpp"

namespace erfinv_stage {

std::vector<MotionSample> executed_motion(const StepSchedule& schedule, const ExecutionResult& result) {
  std::vector<MotionSample> motion;
  const StepGrid grid = schedule.grid();
  motion.push_back({result.start_ns, schedule.position_begin()});
  std::int64_t count = schedule.count_begin;
  for (const EdgeRecord& e : result.edges) {
    if (e.line != DriveLine::kStep || !e.active) continue;
    if (e.step >= 0) count = schedule.count[e.step];  // ramp steps: see the final count below
    motion.push_back({e.actual_ns, grid.position(count)});
  }
  if (result.ramp_steps > 0) motion.back().x = grid.position(result.final_count);
  return motion;
}

std::vector<TrajectoryState> resample_motion(const std::vector<MotionSample>& motion,
                                             const PlanClock& clock, double t_end, double dt) {
  if (motion.empty()) throw InvalidArgument("executed motion samples", 0, "must be >= 1");
  require_positive("executed sample dt", dt);
  require_finite("executed t_end", t_end);
  const auto time_of = [&](std::size_t j) { return clock.plan_time(motion[j].t_ns); };
  const double t_first = time_of(0);
  const double t_last = std::max(time_of(motion.size() - 1), t_end);
  const std::size_t n_dt = static_cast<std::size_t>(std::floor((t_last - t_first) / dt));
  std::vector<double> t, x;
  t.reserve(n_dt + 2);
  x.reserve(n_dt + 2);
  std::size_t j = 0;
  for (std::size_t i = 0; i <= n_dt + 1; ++i) {
    const double ti = std::min(t_first + static_cast<double>(i) * dt, t_last);
    if (!t.empty() && ti <= t.back()) break;
    while (j + 1 < motion.size() && time_of(j + 1) <= ti) ++j;
    double xi = motion[j].x;
    if (j + 1 < motion.size()) {
      const double ta = time_of(j), tb = time_of(j + 1);
      if (tb > ta) xi += (motion[j + 1].x - motion[j].x) * std::clamp((ti - ta) / (tb - ta), 0.0, 1.0);
    }
    t.push_back(ti);
    x.push_back(xi);
  }
  const std::vector<double> v = finite_difference(t, x);
  const std::vector<double> a = finite_difference(t, v);
  std::vector<TrajectoryState> out(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) out[i] = {t[i], x[i], v[i], a[i]};
  return out;
}

ExecutedCapture executed_capture(const CapturePlan& plan, const std::vector<MotionSample>& motion,
                                 const ExecutionResult& result, const PlanClock& clock, double dt) {
  ExecutedCapture e;
  e.samples = resample_motion(motion, clock, plan.move.t_end(), dt);
  e.exposed = result.trigger_rise_ns >= 0;
  if (e.exposed) {
    e.exposure_start = clock.plan_time(result.trigger_rise_ns);
    e.exposure_end =
        clock.plan_time(result.trigger_fall_ns >= 0 ? result.trigger_fall_ns : result.trigger_rise_ns);
    e.exposure_start_x = result.trigger_rise_x;
    e.exposure_end_x = result.trigger_fall_x;
  }
  for (const EdgeRecord& r : result.edges)
    if (r.line == DriveLine::kTrigger && r.step == kFramePulseStep)
      (r.active ? e.frame_starts : e.frame_ends).push_back(clock.plan_time(r.actual_ns));
  e.frame_ends.resize(std::min(e.frame_ends.size(), e.frame_starts.size()));
  e.frame_starts.resize(e.frame_ends.size());  // a stop may cut the last one
  e.t_center = plan.t_center;
  e.t_final = e.samples.back().t;
  return e;
}

}  // namespace erfinv_stage
