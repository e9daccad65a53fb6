#include "erfinv_stage/core/exposure_profile.hpp"

#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

double ExposureProfile::clamp_time(double s) const {
  if (std::isnan(s)) throw InvalidArgument("s (time from the window centre)", s, "must not be NaN");
  const double h = tau() / 2;
  return std::clamp(s, -h, h);
}

double ExposureProfile::clamp_position(double y) const {
  if (std::isnan(y)) throw InvalidArgument("y (position from x_eps)", y, "must not be NaN");
  const double g = gamma();
  return std::clamp(y, -g, g);
}

}  // namespace erfinv_stage
