// The exposure window as a trajectory segment: an ExposureProfile placed at time t_c and
// position x_eps (x = x_eps + y(t - t_c)), over [t_c - tau/2, t_c + tau/2].
#pragma once

#include <memory>

#include "erfinv_stage/core/exposure_profile.hpp"
#include "erfinv_stage/core/trajectory.hpp"

namespace erfinv_stage {

class ExposureSegment : public TrajectorySegment {
 public:
  // Throws InvalidArgument for a null profile or non-finite t_c / x_eps.
  ExposureSegment(std::shared_ptr<const ExposureProfile> profile, double t_c, double x_eps);

  double t_begin() const override { return t_c_ - profile_->tau() / 2; }
  double t_end() const override { return t_c_ + profile_->tau() / 2; }
  TrajectoryState state(double t) const override;
  int direction() const override { return 1; }  // every profile runs from -gamma to +gamma
  // Exact: the profile's own t(y) (closed form for erfinv).
  double time_at(double x) const override;
  bool in_exposure() const override { return true; }
  double peak_speed() const override { return profile_->peak_speed(); }
  double peak_acceleration() const override { return profile_->peak_acceleration(); }
  // E^2 from the profile (closed form where one exists; the generic quadrature of the base
  // class agrees, see test_trajectory, but costs a numeric x(t) per node for table shapes).
  double acceleration_squared_integral() const override {
    const double e = profile_->control_effort();
    return e * e;
  }

  const ExposureProfile& profile() const { return *profile_; }
  double t_center() const { return t_c_; }
  double x_eps() const { return x_eps_; }

 private:
  std::shared_ptr<const ExposureProfile> profile_;
  double t_c_, x_eps_;
};

}  // namespace erfinv_stage
