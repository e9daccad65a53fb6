// linear: constant speed 2 gamma / tau through the window, a box PSF of width 2 gamma.
#pragma once

#include "erfinv_stage/core/exposure_profile.hpp"

namespace erfinv_stage {

class LinearProfile : public ExposureProfile {
 public:
  LinearProfile(double tau, double gamma);
  std::string name() const override { return "linear"; }
  double tau() const override { return tau_; }
  double gamma() const override { return gamma_; }
  double position(double s) const override;
  double velocity(double s) const override;
  double acceleration(double s) const override;
  double time_at(double y) const override;
  double residence_cdf(double y) const override;
  double residence_density(double y) const override;
  double entry_speed() const override { return speed_; }
  double entry_acceleration() const override { return 0.0; }
  double min_speed() const override { return speed_; }
  double peak_speed() const override { return speed_; }
  double peak_acceleration() const override { return 0.0; }
  double control_effort() const override { return 0.0; }

 private:
  double tau_, gamma_, speed_;
};

}  // namespace erfinv_stage
