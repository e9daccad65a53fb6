#include "erfinv_stage/timing/drive_config.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

DriveConfig DriveConfig::from_motor(double motor_steps_per_rev, double microsteps, double lead_mm) {
  require_positive("motor_steps_per_rev", motor_steps_per_rev);
  require_positive("microsteps", microsteps);
  require_positive("lead_mm", lead_mm);
  DriveConfig c;
  c.steps_per_mm = motor_steps_per_rev * microsteps / lead_mm;
  return c;
}

double DriveConfig::min_step_interval() const {
  return std::max(1.0 / max_step_rate, step_pulse_width + min_pulse_width);
}

void DriveConfig::validate() const {
  require_positive("steps_per_mm", steps_per_mm);
  if (direction_polarity != 1 && direction_polarity != -1)
    throw InvalidArgument("direction_polarity", direction_polarity, "must be +1 or -1");
  require_positive("min_pulse_width", min_pulse_width);
  require_at_least("step_pulse_width", step_pulse_width, min_pulse_width);
  require_non_negative("dir_setup", dir_setup);
  require_non_negative("dir_hold", dir_hold);
  require_positive("max_step_rate", max_step_rate);
  // The engine turns these into whole nanoseconds (a 1e300 s pulse was UB there).
  const std::string engine = " s (2^53 ns, the step engine's clock range)";
  for (const auto& [name, value] : {std::pair{"min_pulse_width", min_pulse_width},
                                    std::pair{"step_pulse_width", step_pulse_width},
                                    std::pair{"dir_setup", dir_setup}, std::pair{"dir_hold", dir_hold},
                                    std::pair{"1 / max_step_rate", 1.0 / max_step_rate}})
    if (!(value <= kMaxScheduleSpan))
      throw InvalidArgument(name, value, "must be <= " + number(kMaxScheduleSpan) + engine,
                            kMaxScheduleSpan);
}

}  // namespace erfinv_stage
