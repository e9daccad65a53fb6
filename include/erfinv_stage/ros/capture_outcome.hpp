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

// What goes out while the move still runs: capture_stream.hpp.

}  // namespace erfinv_stage
