#include "erfinv_stage/timing/stage_job.hpp"

#include <cmath>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/timing/schedule_validation.hpp"

namespace erfinv_stage {

StageJob::StageJob(std::string id, Trajectory move, StepSchedule schedule)
    : id_(std::move(id)), move_(std::move(move)) {
  validate_step_schedule(schedule);
  schedule_ = std::make_shared<const StepSchedule>(std::move(schedule));
}

void StageJob::require_drive_grid(const StageSetup& setup, const CarriagePosition& carriage) {
  if (carriage.grid().steps_per_mm != setup.drive.steps_per_mm)
    throw InvalidArgument("carriage steps_per_mm", carriage.grid().steps_per_mm,
                          "must be the drive's steps_per_mm " + number(setup.drive.steps_per_mm));
}

void require_move_duration(const std::string& what, double value, const Trajectory& move,
                           const StageSetup& setup, double nearest) {
  require_positive("max_move_duration", setup.max_move_duration);
  const double duration = move.t_end() - move.t_begin();
  if (!(duration <= setup.max_move_duration))
    throw InvalidArgument(what, number(value),
                          "makes the move last " + number(duration) + " s, beyond max_move_duration " +
                              number(setup.max_move_duration) + " s" +
                              (std::isnan(nearest) ? std::string() : "; nearest feasible " + number(nearest)),
                          value, nearest);
}

}  // namespace erfinv_stage
