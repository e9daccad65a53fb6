#include "erfinv_stage/core/positioning_move.hpp"

#include <cmath>
#include <memory>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/polynomial_segment.hpp"

namespace erfinv_stage {

Trajectory plan_positioning_move(double from, double to, double v, double a_max, double t0,
                                 double travel_min, double travel_max) {
  require_finite("t0", t0);
  require_positive("positioning speed", v);
  require_positive("positioning a_max", a_max);
  require_in_range("position from", from, travel_min, travel_max);
  require_in_range("position to", to, travel_min, travel_max);

  std::vector<std::shared_ptr<const TrajectorySegment>> segments;
  const double distance = std::fabs(to - from);
  const double sgn = to >= from ? 1.0 : -1.0;
  if (distance == 0.0) {
    segments.push_back(std::make_shared<PolynomialSegment>(PolynomialSegment::rest(t0, 0.0, from)));
    return Trajectory(std::move(segments));
  }
  // Reach the lower of v and the triangular peak sqrt(a d).
  const double peak = std::min(v, std::sqrt(a_max * distance));
  const double t_ramp = peak / a_max;
  const double d_ramp = 0.5 * peak * t_ramp;
  const double d_cruise = std::max(0.0, distance - 2.0 * d_ramp);
  double t = t0, x = from;
  segments.push_back(std::make_shared<PolynomialSegment>(t, t_ramp, x, 0.0, sgn * a_max));
  t += t_ramp;
  x += sgn * d_ramp;
  if (d_cruise > 0.0) {
    const double t_cruise = d_cruise / peak;
    segments.push_back(std::make_shared<PolynomialSegment>(t, t_cruise, x, sgn * peak));
    t += t_cruise;
    x += sgn * d_cruise;
  }
  segments.push_back(std::make_shared<PolynomialSegment>(t, t_ramp, x, sgn * peak, -sgn * a_max));
  return Trajectory(std::move(segments));
}

}  // namespace erfinv_stage
