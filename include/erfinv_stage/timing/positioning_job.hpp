// A positioning move: the carriage from where it rests to `target`, rest to rest
// (plan_positioning_move, trapezoidal), with no trigger. Brings the carriage to a capture's x0.
#pragma once

#include <memory>

#include "erfinv_stage/timing/carriage_position.hpp"
#include "erfinv_stage/timing/stage_job.hpp"

namespace erfinv_stage {

class PositioningJob : public StageJob {
 public:
  // Cruise at `speed` (0: setup.positioning_speed), accelerate at setup.positioning_accel.
  // Null when the carriage is at `target` already (within half a step). Throws InvalidArgument
  // (nothing moves) for a non-finite target or speed, a negative speed, a speed above the
  // stage's v_max, a target off the soft travel, or a schedule too fast for the drive.
  static std::shared_ptr<const PositioningJob> make(double target, double speed,
                                                    const StageSetup& setup,
                                                    const CarriagePosition& carriage);

  double target() const { return target_; }  // mm

 private:
  PositioningJob(double target, Trajectory move, StepSchedule schedule);
  double target_;
};

}  // namespace erfinv_stage
