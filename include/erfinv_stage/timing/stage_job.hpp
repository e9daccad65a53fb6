// A move the stage driver plays: the analytic move and its validated step schedule on the
// carriage's grid. Two kinds share this base: CaptureJob (a commanded capture, trigger on its
// exposure window) and PositioningJob (rest to rest, no trigger). A job is built only from the
// carriage at rest and is immutable afterwards; StageDriver plays it (and can stop any job).
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/trajectory.hpp"
#include "erfinv_stage/timing/carriage_position.hpp"
#include "erfinv_stage/timing/drive_config.hpp"
#include "erfinv_stage/timing/step_schedule.hpp"

namespace erfinv_stage {

// What every job is checked against: the stage's own limits (whatever a message's limits say),
// the drive, the trigger wiring, the tolerance on commanded samples and the positioning move.
struct StageSetup {
  StageLimits limits;              // soft travel, v_max, a_max (0 = no limit)
  DriveConfig drive;
  TriggerConfig trigger;
  double sample_tolerance = 1e-6;  // mm: commanded samples may differ this much from the plan
  double positioning_speed = 50;   // mm/s: a positioning move's cruise speed unless given
  double positioning_accel = 500;  // mm/s^2
  double max_move_duration = 600;  // s: a longer move (a speed of 1e-9 mm/s, say) is refused
};

// Throws InvalidArgument naming `what` unless the move lasts at most setup.max_move_duration.
void require_move_duration(const std::string& what, double value, const Trajectory& move,
                           const StageSetup& setup, double nearest = NAN);

class StageJob {
 public:
  virtual ~StageJob() = default;

  const std::string& id() const { return id_; }
  const Trajectory& move() const { return move_; }
  // Shared, so the executor plays it without a copy.
  const std::shared_ptr<const StepSchedule>& schedule() const { return schedule_; }
  double duration() const { return move_.t_end() - move_.t_begin(); }  // s

 protected:
  // Throws InvalidArgument when the schedule breaks the drive's rules (validate_step_schedule:
  // too fast names the step, its time and the drive's top speed).
  StageJob(std::string id, Trajectory move, StepSchedule schedule);
  // Throws InvalidArgument unless the carriage counts on the drive's grid (same steps_per_mm).
  static void require_drive_grid(const StageSetup& setup, const CarriagePosition& carriage);

 private:
  std::string id_;
  Trajectory move_;
  std::shared_ptr<const StepSchedule> schedule_;
};

}  // namespace erfinv_stage
