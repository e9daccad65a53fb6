#include "erfinv_stage/timing/executed_motion.hpp"

#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/timing/motion_resampler.hpp"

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
  MotionResampler r(clock, dt);
  r.add(motion);
  r.finish(t_end);
  return r.states(0, r.ready());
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
