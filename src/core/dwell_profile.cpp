#include "dwell_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

DwellProfile::DwellProfile(double tau, double gamma, double entry_speed)
    : tau_(tau), gamma_(gamma), v_e_(entry_speed) {
  require_positive("tau", tau);
  require_positive("gamma", gamma);
  require_finite("entry_speed", entry_speed);
  const double v_min = min_entry_speed(tau, gamma);
  if (!(entry_speed >= v_min))
    throw InvalidArgument("entry_speed", entry_speed,
                          "must be >= 4 gamma / tau = " + number(v_min) +
                              " mm/s for the dwell profile (gamma = " + number(gamma) +
                              " mm, tau = " + number(tau) +
                              " s): braking over gamma from a slower entry takes longer than tau/2",
                          v_min);
  d_ = v_e_ * v_e_ / (2 * gamma);
  t_brake_ = 2 * gamma / v_e_;
  dwell_ = std::max(0.0, tau - 2 * t_brake_);  // >= 0; rounding at v_e = 4 gamma/tau only
}

double DwellProfile::position(double s) const {
  s = clamp_time(s);
  const double from_edge = tau_ / 2 - std::fabs(s);  // time since entry / until exit
  if (from_edge >= t_brake_) return 0.0;
  const double y = gamma_ - from_edge * (v_e_ - d_ * from_edge / 2);
  return s < 0 ? -y : y;
}

double DwellProfile::velocity(double s) const {
  s = clamp_time(s);
  const double from_edge = tau_ / 2 - std::fabs(s);
  return from_edge >= t_brake_ ? 0.0 : v_e_ - d_ * from_edge;
}

double DwellProfile::acceleration(double s) const {
  s = clamp_time(s);
  const double from_edge = tau_ / 2 - std::fabs(s);
  if (from_edge >= t_brake_) return 0.0;
  return s < 0 ? -d_ : d_;
}

double DwellProfile::time_from_entry(double y) const {
  // Solve -gamma + v_e t - d t^2/2 = y (y <= 0). v_e^2 - 2 d (y + gamma) = v_e^2 |y| / gamma,
  // so t = 2 (y + gamma) / (v_e (1 + sqrt(|y| / gamma))) without cancellation.
  return 2 * (y + gamma_) / (v_e_ * (1 + std::sqrt(std::fabs(y) / gamma_)));
}

double DwellProfile::time_at(double y) const {
  y = clamp_position(y);
  if (y <= 0) return -tau_ / 2 + time_from_entry(y);
  return tau_ / 2 - time_from_entry(-y);
}

double DwellProfile::residence_cdf(double y) const {
  y = clamp_position(y);
  if (y < 0) return time_from_entry(y);
  return tau_ - time_from_entry(-y);  // from y = 0 on, the rest is included
}

double DwellProfile::residence_density(double y) const {
  y = clamp_position(y);
  if (y == 0) return std::numeric_limits<double>::infinity();
  return 1.0 / (v_e_ * std::sqrt(std::fabs(y) / gamma_));
}

double DwellProfile::control_effort() const { return d_ * std::sqrt(2 * t_brake_); }

}  // namespace erfinv_stage
