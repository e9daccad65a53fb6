#include "erfinv_stage/core/exposure_segment.hpp"

#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

ExposureSegment::ExposureSegment(std::shared_ptr<const ExposureProfile> profile, double t_c,
                                 double x_eps)
    : profile_(std::move(profile)), t_c_(t_c), x_eps_(x_eps) {
  if (!profile_) throw InvalidArgument("exposure profile", NAN, "must not be null");
  require_finite("t_c", t_c);
  require_finite("x_eps", x_eps);
}

TrajectoryState ExposureSegment::state(double t) const {
  const double half = profile_->tau() / 2;
  const double s = std::clamp(t - t_c_, -half, half);
  TrajectoryState st;
  st.t = t_c_ + s;
  st.x = x_eps_ + profile_->position(s);
  st.v = profile_->velocity(s);
  st.a = profile_->acceleration(s);
  return st;
}

double ExposureSegment::time_at(double x) const {
  const double g = profile_->gamma();
  return t_c_ + profile_->time_at(std::clamp(x - x_eps_, -g, g));
}

}  // namespace erfinv_stage
