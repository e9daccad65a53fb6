// dwell: the stop-and-shoot baseline. From v_e at y = -gamma it decelerates at the constant
// d = v_e^2 / (2 gamma) to rest at x_eps (time 2 gamma / v_e), dwells T = tau - 4 gamma / v_e,
// then accelerates out at d, mirrored. Needs v_e >= 4 gamma / tau (T >= 0; at equality it is
// the parabolic profile). The RTD is 1/(v_e sqrt(|y|/gamma)) plus a Dirac mass T at x_eps, so
// residence_cdf jumps by T at y = 0 and the PSF is almost a Dirac.
#pragma once

#include "erfinv_stage/core/exposure_profile.hpp"

namespace erfinv_stage {

class DwellProfile : public ExposureProfile {
 public:
  DwellProfile(double tau, double gamma, double entry_speed);
  static double min_entry_speed(double tau, double gamma) { return 4 * gamma / tau; }

  std::string name() const override { return "dwell"; }
  double tau() const override { return tau_; }
  double gamma() const override { return gamma_; }
  double position(double s) const override;
  double velocity(double s) const override;
  double acceleration(double s) const override;  // -d, 0 at rest, +d
  double time_at(double y) const override;        // first arrival: -T/2 at y = 0
  double residence_cdf(double y) const override;  // includes the rest from y = 0 on
  double residence_density(double y) const override;  // continuous part; +inf at 0
  double entry_speed() const override { return v_e_; }
  double entry_acceleration() const override { return -d_; }
  double min_speed() const override { return 0.0; }
  double peak_speed() const override { return v_e_; }
  double peak_acceleration() const override { return d_; }
  double control_effort() const override;  // d sqrt(4 gamma / v_e)

  double dwell_time() const { return dwell_; }  // T, s

 private:
  // Time from entry until y (< 0 side), s.
  double time_from_entry(double y) const;
  double tau_, gamma_, v_e_, d_, t_brake_, dwell_;
};

}  // namespace erfinv_stage
