#include "linear_profile.hpp"

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

LinearProfile::LinearProfile(double tau, double gamma) : tau_(tau), gamma_(gamma) {
  require_positive("tau", tau);
  require_positive("gamma", gamma);
  speed_ = 2 * gamma / tau;
}

double LinearProfile::position(double s) const { return speed_ * clamp_time(s); }
double LinearProfile::velocity(double s) const {
  clamp_time(s);
  return speed_;
}
double LinearProfile::acceleration(double s) const {
  clamp_time(s);
  return 0.0;
}
double LinearProfile::time_at(double y) const { return clamp_position(y) / speed_; }
double LinearProfile::residence_cdf(double y) const {
  return (clamp_position(y) + gamma_) / speed_;
}
double LinearProfile::residence_density(double y) const {
  clamp_position(y);
  return 1.0 / speed_;
}

}  // namespace erfinv_stage
