#include "parabolic_profile.hpp"

#include <cmath>
#include <limits>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

ParabolicProfile::ParabolicProfile(double tau, double gamma) : tau_(tau), gamma_(gamma) {
  require_positive("tau", tau);
  require_positive("gamma", gamma);
  k_ = 4 * gamma / (tau * tau);
}

double ParabolicProfile::position(double s) const {
  s = clamp_time(s);
  return std::copysign(k_ * s * s, s);
}
double ParabolicProfile::velocity(double s) const { return 2 * k_ * std::fabs(clamp_time(s)); }
double ParabolicProfile::acceleration(double s) const {
  return clamp_time(s) < 0 ? -2 * k_ : 2 * k_;
}
double ParabolicProfile::time_at(double y) const {
  y = clamp_position(y);
  return std::copysign(std::sqrt(std::fabs(y) / k_), y);
}
double ParabolicProfile::residence_cdf(double y) const {
  y = clamp_position(y);
  // tau/2 -+ sqrt(|y|/k), written so that each side stays exact near its own edge.
  const double r = std::sqrt(std::fabs(y) / k_);
  return y < 0 ? tau_ / 2 - r : tau_ / 2 + r;
}
double ParabolicProfile::residence_density(double y) const {
  y = clamp_position(y);
  if (y == 0) return std::numeric_limits<double>::infinity();
  return 1.0 / (2 * std::sqrt(k_ * std::fabs(y)));
}
double ParabolicProfile::control_effort() const { return 2 * k_ * std::sqrt(tau_); }

}  // namespace erfinv_stage
