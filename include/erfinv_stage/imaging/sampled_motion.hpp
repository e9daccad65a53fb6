// A carriage motion known only by samples (executed, measured, or a plan sampled densely):
// positions x (mm) at strictly ascending times t (s), joined linearly. This is the same model
// psf_from_samples uses, so an image rendered from it and the PSF built from it agree.
#pragma once

#include <utility>
#include <vector>

namespace erfinv_stage {

class Trajectory;

class SampledMotion {
 public:
  SampledMotion() = default;
  // Throws InvalidArgument unless t and x have the same size >= 2, are finite and t is strictly
  // ascending.
  SampledMotion(std::vector<double> t, std::vector<double> x);
  // Samples an analytic move every dt seconds (both end points included).
  static SampledMotion from_trajectory(const Trajectory& trajectory, double dt);

  const std::vector<double>& t() const { return t_; }
  const std::vector<double>& x() const { return x_; }
  double t_begin() const { return t_.front(); }
  double t_end() const { return t_.back(); }

  // Linear interpolation; clamped to the end samples outside [t_begin, t_end].
  double position(double time) const;
  // Smallest and largest x over [t0, t1] (t0 <= t1, clamped to the sampled span).
  std::pair<double, double> range(double t0, double t1) const;
  // Largest |dx/dt| over [t0, t1], mm/s.
  double peak_speed(double t0, double t1) const;

 private:
  std::vector<double> t_, x_;
};

}  // namespace erfinv_stage
