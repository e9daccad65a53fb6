// A capture the stage driver flies: the exact analytic plan a commanded trajectory was sampled
// from, checked against those samples, the stage and the drive, with the camera trigger on the
// plan's exposure window. The ROS layer turns the StageTrajectory message into the samples
// (samples_from_msg) and the plan (plan_from_msg); everything else is here.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/exposure_window.hpp"
#include "erfinv_stage/core/trajectory.hpp"
#include "erfinv_stage/timing/carriage_position.hpp"
#include "erfinv_stage/timing/stage_job.hpp"

namespace erfinv_stage {

class CaptureJob : public StageJob {
 public:
  // Checks, in this order, and throws InvalidArgument at the first failure (naming the value and
  // the bound; nothing has moved):
  //  1. the samples: at least 2, finite t, x (and v, a), t strictly increasing, every x within
  //     the stage's soft travel;
  //  2. the plan is executable (not paper_timing, which starts and ends at speed);
  //  3. the sample times lie within the plan's span, and every sample x within
  //     setup.sample_tolerance of the plan at that time (the samples are this plan);
  //  4. the plan's start and end within the travel, its peak speed and acceleration within the
  //     stage's v_max and a_max;
  //  5. the plan starts at the carriage (within half a step);
  //  6. its step schedule from the carriage's count, with the trigger, keeps the drive's rules
  //     (validate_step_schedule).
  static std::shared_ptr<const CaptureJob> make(std::string id,
                                                const std::vector<TrajectoryState>& samples,
                                                CapturePlan plan, const StageSetup& setup,
                                                const CarriagePosition& carriage);

  const CapturePlan& plan() const { return plan_; }
  ExposureWindow exposure_window() const {
    return {plan_.exposure_start, plan_.exposure_end, plan_.request.x_eps};
  }

 private:
  CaptureJob(std::string id, CapturePlan plan, StepSchedule schedule);
  CapturePlan plan_;
};

// Step 1 alone (also the check of any commanded sample list): throws InvalidArgument.
void check_trajectory_samples(const std::vector<TrajectoryState>& samples, const StageLimits& limits);

}  // namespace erfinv_stage
