// The general profile engine: any positive RTD shape f on [-gamma, gamma], scaled so that
// tau_r = scale * f integrates to tau. t(y) = t_c - tau/2 + integral_{-gamma}^{y} tau_r is
// monotone, so x(t) is its inverse. The cumulative integral is tabulated on a dense grid
// (the shape's integral per cell: Gauss-Legendre, exact for the polynomial shapes, or the
// shape's closed form) and refined inside a cell; x(t) is
// found by toms748 inside the bracketing cell, to a few ulps of gamma.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "erfinv_stage/core/exposure_profile.hpp"
#include "rtd_shape.hpp"

namespace erfinv_stage {

class RtdShapeProfile : public ExposureProfile {
 public:
  RtdShapeProfile(std::shared_ptr<const RtdShape> shape, double tau, double gamma,
                  double delta = 0.0);

  std::string name() const override { return shape_->name(); }
  double tau() const override { return tau_; }
  double gamma() const override { return gamma_; }
  double position(double s) const override;
  double velocity(double s) const override;
  double acceleration(double s) const override;
  double time_at(double y) const override;
  double residence_cdf(double y) const override;
  double residence_density(double y) const override;
  double entry_speed() const override;
  double entry_acceleration() const override;
  double min_speed() const override { return min_speed_; }
  double peak_speed() const override { return peak_speed_; }
  double peak_acceleration() const override { return peak_accel_; }
  double control_effort() const override { return effort_; }
  double delta() const override { return delta_; }
  double amplitude() const override { return delta_ > 0 ? residence_density(0.0) : 0.0; }

 private:
  double acceleration_at(double y) const;
  std::size_t cell_of(double y) const;
  double partial(std::size_t cell, double y) const;  // integral of f over [grid_[cell], y]

  std::shared_ptr<const RtdShape> shape_;
  double tau_, gamma_, delta_;
  double scale_ = 0;              // tau / integral of f
  std::vector<double> grid_;      // cell edges, -gamma .. gamma
  std::vector<double> cumulative_;  // integral of f from -gamma to each edge
  double min_speed_ = 0, peak_speed_ = 0, peak_accel_ = 0, effort_ = 0;
};

}  // namespace erfinv_stage
