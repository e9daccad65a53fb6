// What a played schedule did, for the stage driver's "executed" trajectory: the motion on the
// executor's clock, and that motion resampled on plan time with its velocity and acceleration.
#pragma once

#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/trajectory.hpp"
#include "erfinv_stage/timing/drive_backend.hpp"
#include "erfinv_stage/timing/plan_clock.hpp"
#include "erfinv_stage/timing/step_executor.hpp"
#include "erfinv_stage/timing/step_schedule.hpp"

namespace erfinv_stage {

// The motion the driver played, on every backend: the schedule's start position at
// result.start_ns, then the motor count after each STEP active edge at its actual time. Stop-ramp
// steps carry no count of their own: the last sample is moved to the result's final count
// instead. (A backend's ground truth, DriveBackend::ground_truth, is kept apart: the mock's
// simulated carriage is what the camera sees, not what the driver knows.)
std::vector<MotionSample> executed_motion(const StepSchedule& schedule, const ExecutionResult& result);

// `motion` on plan time (clock: the execution's mapping), every dt from its first sample to
// max(its last sample, t_end) (a stopped move is shown at rest up to the plan's end), the end
// exactly once. Positions are joined linearly between samples (several samples at one time: the
// last counts); v and a are finite_difference of x and of v (central inside, one-sided at the
// ends). Throws InvalidArgument when motion is empty or dt is not > 0.
std::vector<TrajectoryState> resample_motion(const std::vector<MotionSample>& motion,
                                             const PlanClock& clock, double t_end, double dt);

// A played capture on plan time: what the carriage did and when the trigger fired.
struct ExecutedCapture {
  std::vector<TrajectoryState> samples;  // resample_motion up to the plan's end
  bool exposed = false;                  // the trigger rose
  double exposure_start = 0, exposure_end = 0;      // s: its rise and fall (no fall: the rise)
  double exposure_start_x = 0, exposure_end_x = 0;  // mm, commanded position at those edges
  double t_center = 0;                   // s, the plan's
  double t_final = 0;                    // s, the last sample (the carriage at rest)
  // pulse_train: the frame pulses' actual rises and falls, s (empty otherwise)
  std::vector<double> frame_starts, frame_ends;
};

ExecutedCapture executed_capture(const CapturePlan& plan, const std::vector<MotionSample>& motion,
                                 const ExecutionResult& result, const PlanClock& clock, double dt);

}  // namespace erfinv_stage
