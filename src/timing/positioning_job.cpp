#include "erfinv_stage/timing/positioning_job.hpp"

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/positioning_move.hpp"

#include <cmath>

namespace erfinv_stage {

PositioningJob::PositioningJob(double target, Trajectory move, StepSchedule schedule)
    : StageJob("move_to " + number(target) + " mm", std::move(move), std::move(schedule)),
      target_(target) {}

std::shared_ptr<const PositioningJob> PositioningJob::make(double target, double speed,
                                                           const StageSetup& setup,
                                                           const CarriagePosition& carriage) {
  require_drive_grid(setup, carriage);
  require_finite("move_to position", target);
  require_finite("move_to speed", speed);
  if (speed < 0) throw InvalidArgument("move_to speed", speed, "must be >= 0 (0: positioning_speed)");
  const double v = speed > 0 ? speed : setup.positioning_speed;
  const StageLimits& L = setup.limits;
  if (L.v_max > 0) require_at_most("move_to speed (stage v_max)", v, L.v_max);
  require_in_range("move_to position (soft travel limit)", target, L.travel_min, L.travel_max);
  const double here = carriage.position();
  Trajectory move = plan_positioning_move(here, target, v, setup.positioning_accel, 0.0,
                                          L.travel_min, L.travel_max);
  if (carriage.at(target)) return nullptr;
  // The slowest cruise that still ends within max_move_duration (d / v + v / a <= T).
  const double d = std::fabs(target - here), a = setup.positioning_accel, T = setup.max_move_duration;
  const double disc = a * a * T * T - 4 * a * d;
  require_move_duration("move_to speed", v, move, setup, disc >= 0 ? (a * T - std::sqrt(disc)) / 2 : NAN);
  StepSchedule schedule =
      build_step_schedule(move, setup.drive, carriage.home_position(), carriage.count());
  return std::shared_ptr<const PositioningJob>(
      new PositioningJob(target, std::move(move), std::move(schedule)));
}

}  // namespace erfinv_stage
