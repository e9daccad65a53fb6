#include "erfinv_profile.hpp"

#include <boost/math/constants/constants.hpp>
#include <boost/math/special_functions/erf.hpp>

#include <cmath>

#include "dawson.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "gaussian_rtd_solver.hpp"

namespace erfinv_stage {

namespace {
const double kSqrt2 = std::sqrt(2.0);
const double kPi = boost::math::constants::pi<double>();
// u below this is a flat RTD to double precision (the linear profile: use it); the figures
// (delta^2, the control effort) lose every digit and end in NaN far beyond it (delta = 1e300).
constexpr double kMinU = 1e-6;
}  // namespace

ErfinvProfile::ErfinvProfile(double tau, double gamma, double delta)
    : tau_(tau), gamma_(gamma), delta_(delta) {
  require_positive("tau", tau);
  require_positive("gamma", gamma);
  require_positive("delta", delta);
  const double delta_min = gamma / (kSqrt2 * kMaxGaussianU);
  if (delta < delta_min)
    throw InvalidArgument("delta", delta,
                          "must be >= gamma / (25 sqrt 2) = " + number(delta_min) +
                              " mm (a narrower Gaussian needs an entry speed beyond 1e270 mm/s)",
                          delta_min);
  const double delta_max = gamma / (kSqrt2 * kMinU);
  if (delta > delta_max)
    throw InvalidArgument("delta", delta,
                          "must be <= gamma / (1e-6 sqrt 2) = " + number(delta_max) +
                              " mm (wider, the RTD is flat to double precision: use the linear profile)",
                          delta_max);
  u_ = gamma / (kSqrt2 * delta);
  erf_u_ = std::erf(u_);
  erfc_u_ = std::erfc(u_);
  a_ = gaussian_amplitude(gamma, tau, delta);
  v_e_ = std::exp(u_ * u_) / a_;
}

ErfinvProfile ErfinvProfile::from_entry_speed(double tau, double gamma, double entry_speed) {
  return ErfinvProfile(tau, gamma, solve_delta(gamma, tau, entry_speed));
}

double ErfinvProfile::position(double s) const {
  s = clamp_time(s);
  // The erfinv argument is erf(u) * 2s/tau (so x(t_c -+ tau/2) = x_eps -+ gamma). Near +-1
  // use its complement 1 - |z| = erfc(u) + erf(u) (tau - 2|s|)/tau, formed without cancelling.
  const double z = erf_u_ * (2 * s / tau_);
  if (std::fabs(z) <= 0.5) return kSqrt2 * delta_ * boost::math::erf_inv(z);
  const double w = erfc_u_ + erf_u_ * ((tau_ - 2 * std::fabs(s)) / tau_);
  return std::copysign(kSqrt2 * delta_ * boost::math::erfc_inv(w), s);
}

double ErfinvProfile::velocity(double s) const {
  const double y = position(s);
  return std::exp(y * y / (2 * delta_ * delta_)) / a_;
}

double ErfinvProfile::acceleration(double s) const {
  // xddot = y exp(y^2/delta^2) / (delta^2 A^2) = y xdot^2 / delta^2
  const double y = position(s);
  const double v = std::exp(y * y / (2 * delta_ * delta_)) / a_;
  return y * v * v / (delta_ * delta_);
}

double ErfinvProfile::time_at(double y) const {
  y = clamp_position(y);
  return a_ * delta_ * std::sqrt(kPi / 2) * std::erf(y / (kSqrt2 * delta_));
}

double ErfinvProfile::residence_cdf(double y) const {
  y = clamp_position(y);
  const double c = a_ * delta_ * std::sqrt(kPi / 2);
  const double q = y / (kSqrt2 * delta_);
  // erf(q) + erf(u); on the left tail erfc(|q|) - erfc(u) keeps the small values' digits.
  if (q < -0.5) return c * (std::erfc(-q) - erfc_u_);
  return c * (std::erf(q) + erf_u_);
}

double ErfinvProfile::residence_density(double y) const {
  y = clamp_position(y);
  return a_ * std::exp(-y * y / (2 * delta_ * delta_));
}

double ErfinvProfile::control_effort() const {
  // E^2 = e^{a gamma^2} / (a delta^4 A^3) (gamma - D(sqrt(a) gamma)/sqrt(a)), a = 3/(2 delta^2);
  // with x = sqrt(a) gamma = sqrt3 u the bracket is (x - D(x)) / sqrt(a). Logs avoid overflow.
  const double a = 1.5 / (delta_ * delta_);
  const double x = std::sqrt(a) * gamma_;
  const double log_e2 = a * gamma_ * gamma_ - std::log(a) - 4 * std::log(delta_) -
                        3 * std::log(a_) + std::log(x_minus_dawson(x) / std::sqrt(a));
  return std::exp(0.5 * log_e2);
}

}  // namespace erfinv_stage
