#include "stop_ramp.hpp"

#include <cmath>
#include <memory>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/polynomial_segment.hpp"

namespace erfinv_stage {

StepSchedule stop_ramp_schedule(const DriveConfig& drive, double x_origin, std::int64_t count,
                                double t_start, double v0, double deceleration) {
  drive.validate();
  require_finite("stop ramp start time", t_start);
  require_finite("stop ramp speed", v0);
  require_positive("stop deceleration", deceleration);
  require_at_most("stop ramp |speed|", std::fabs(v0), drive.max_speed() * (1 + 1e-9));
  const double x = drive.grid(x_origin).position(count);
  const double duration = std::fabs(v0) / deceleration;
  if (duration <= 0)
    return step_schedule_from_times(drive, x_origin, count, t_start, t_start, {}, {});
  const double a = v0 > 0 ? -deceleration : deceleration;
  Trajectory ramp({std::make_shared<PolynomialSegment>(t_start, duration, x, v0, a)});
  return build_step_schedule(ramp, drive, x_origin, count);
}

}  // namespace erfinv_stage
