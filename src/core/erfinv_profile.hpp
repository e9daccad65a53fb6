// erfinv: the Gaussian RTD tau_r(y) = A exp(-y^2 / (2 delta^2)) flown in closed form (eq. 14):
//   x(s) = sqrt2 delta erfinv( sqrt(2/pi) s / (A delta) ),
//   t(y) = A delta sqrt(pi/2) erf( y / (sqrt2 delta) ).
#pragma once

#include "erfinv_stage/core/exposure_profile.hpp"

namespace erfinv_stage {

class ErfinvProfile : public ExposureProfile {
 public:
  // Throws InvalidArgument for bad tau, gamma, delta (delta must keep the entry speed finite).
  ErfinvProfile(double tau, double gamma, double delta);
  // delta solved from the entry speed (must be > 2 gamma / tau).
  static ErfinvProfile from_entry_speed(double tau, double gamma, double entry_speed);

  std::string name() const override { return "erfinv"; }
  double tau() const override { return tau_; }
  double gamma() const override { return gamma_; }
  double position(double s) const override;
  double velocity(double s) const override;
  double acceleration(double s) const override;
  double time_at(double y) const override;
  double residence_cdf(double y) const override;
  double residence_density(double y) const override;
  double entry_speed() const override { return v_e_; }
  double entry_acceleration() const override { return -gamma_ * v_e_ * v_e_ / (delta_ * delta_); }
  double min_speed() const override { return 1.0 / a_; }
  double peak_speed() const override { return v_e_; }
  double peak_acceleration() const override { return -entry_acceleration(); }
  // Closed form with Dawson's integral (docs/MATH.md §4.5).
  double control_effort() const override;
  double delta() const override { return delta_; }
  double amplitude() const override { return a_; }

 private:
  double tau_, gamma_, delta_, a_, u_, erf_u_, erfc_u_, v_e_;
};

}  // namespace erfinv_stage
