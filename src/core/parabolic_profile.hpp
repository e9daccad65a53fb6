// parabolic: two parabolic arcs y = sign(s) k s^2, k = 4 gamma / tau^2 (the paper's
// experiment). Speed 4 gamma / tau at the edges, 0 at x_eps; RTD 1 / (2 sqrt(k |y|)).
#pragma once

#include "erfinv_stage/core/exposure_profile.hpp"

namespace erfinv_stage {

class ParabolicProfile : public ExposureProfile {
 public:
  ParabolicProfile(double tau, double gamma);
  std::string name() const override { return "parabolic"; }
  double tau() const override { return tau_; }
  double gamma() const override { return gamma_; }
  double position(double s) const override;
  double velocity(double s) const override;
  double acceleration(double s) const override;  // -2k before x_eps, +2k from it on
  double time_at(double y) const override;
  double residence_cdf(double y) const override;
  double residence_density(double y) const override;  // +inf at y = 0 (integrable)
  double entry_speed() const override { return k_ * tau_; }
  double entry_acceleration() const override { return -2 * k_; }
  double min_speed() const override { return 0.0; }
  double peak_speed() const override { return k_ * tau_; }
  double peak_acceleration() const override { return 2 * k_; }
  double control_effort() const override;  // 2k sqrt(tau)

  double k() const { return k_; }  // mm/s^2

 private:
  double tau_, gamma_, k_;
};

}  // namespace erfinv_stage
