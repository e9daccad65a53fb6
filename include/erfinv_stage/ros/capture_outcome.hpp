// What the stage driver publishes when a capture ends, built from its JobReport: the action
// result (with the executed PSF and its L1 distance to the planned one), the exposure event, the
// executed trajectory (what the driver played: motor counts at the actual edge times) and, on the
// mock, the simulated carriage's ground truth for the mock camera (its exposure window shifted by
// the mock's trigger latency: when the sensor really integrated).
#pragma once

#include <erfinv_stage/ExecuteTrajectoryAction.h>
#include <ros/time.h>

#include <optional>
#include <string>

#include "erfinv_stage/ros/stage_driver_params.hpp"
#include "erfinv_stage/timing/capture_job.hpp"
#include "erfinv_stage/timing/mock_drive.hpp"
#include "erfinv_stage/timing/stage_driver.hpp"

namespace erfinv_stage {

struct CaptureOutcome {
  ExecuteTrajectoryResult result;        // result.executed, .exposure, .psf filled
  bool exposed = false;                  // publish result.exposure (valid and exposed)
  std::optional<StageTrajectory> ground_truth;  // the mock's
  std::string psf_error;                 // why there is no executed PSF (not exposed, bad plan)
};

// `t_zero`: ROS time of plan time 0; `trigger_latency`: the mock's (s; 0 elsewhere).
CaptureOutcome capture_outcome(const CaptureJob& job, const JobReport& report,
                               const StageTrajectory& goal, const StageDriverParams& params,
                               const ros::Time& t_zero, double trigger_latency);

// The mock's exposure while the move still runs, for the mock camera to render it at once: the
// exposure event (start and end: the trigger edges, the same stamps as the final one; x_start and
// x_end: the plan's position at those edges) and the simulated carriage so far on plan time (its
// exposure window shifted by the trigger latency, its samples ending where the truth ends now).
struct EarlyExposure {
  ExposureEvent exposure;
  StageTrajectory ground_truth;
};

// None while the capture trigger has not fallen (`exposures`: the mock's, the first one is the
// capture's), when it fell before its planned time (a stop cut the exposure short: void), when
// the job has frame pulses (pulse_train: they follow the exposure, so the event waits for the
// move's end), or when the truth does not reach the exposure end yet. A move aborted after a
// whole exposure (lateness later on) has had its exposure published: the coordinator goes by
// the move's result and retries with a new trajectory id. Throws InvalidArgument for times
// beyond ros::Time's range.
std::optional<EarlyExposure> early_exposure(const CaptureJob& job,
                                            const std::vector<MockExposure>& exposures,
                                            const std::vector<MotionSample>& truth,
                                            const PlanClock& clock, const StageTrajectory& goal,
                                            const StageDriverParams& params, const ros::Time& t_zero,
                                            double trigger_latency);

}  // namespace erfinv_stage
