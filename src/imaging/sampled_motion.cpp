#include "erfinv_stage/imaging/sampled_motion.hpp"

#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/trajectory.hpp"

namespace erfinv_stage {

SampledMotion::SampledMotion(std::vector<double> t, std::vector<double> x)
    : t_(std::move(t)), x_(std::move(x)) {
  if (t_.size() != x_.size())
    throw InvalidArgument("motion samples x.size()", static_cast<double>(x_.size()),
                          "must equal t.size() = " + number(static_cast<double>(t_.size())));
  require_at_least("motion samples t.size()", static_cast<double>(t_.size()), 2);
  for (std::size_t i = 0; i < t_.size(); ++i) {
    require_finite("motion sample t[" + std::to_string(i) + "]", t_[i]);
    require_finite("motion sample x[" + std::to_string(i) + "]", x_[i]);
    if (i > 0 && !(t_[i] > t_[i - 1]))
      throw InvalidArgument("motion sample t[" + std::to_string(i) + "]", t_[i],
                            "times must be strictly ascending (t[" + std::to_string(i - 1) +
                                "] = " + number(t_[i - 1]) + ")");
  }
}

SampledMotion SampledMotion::from_trajectory(const Trajectory& trajectory, double dt) {
  require_positive("sample dt", dt);
  std::vector<double> t, x;
  for (const auto& s : trajectory.sample(dt)) {
    if (!t.empty() && !(s.t > t.back())) continue;  // sample() may repeat the end point
    t.push_back(s.t);
    x.push_back(s.x);
  }
  return SampledMotion(std::move(t), std::move(x));
}

double SampledMotion::position(double time) const {
  if (time <= t_.front()) return x_.front();
  if (time >= t_.back()) return x_.back();
  const auto hi = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), time) - t_.begin());
  const std::size_t lo = hi - 1;
  const double f = (time - t_[lo]) / (t_[hi] - t_[lo]);
  return x_[lo] + f * (x_[hi] - x_[lo]);
}

std::pair<double, double> SampledMotion::range(double t0, double t1) const {
  if (t1 < t0) throw InvalidArgument("interval end", t1, "must be >= its start " + number(t0));
  double lo = position(t0), hi = lo;
  const double end = position(t1);
  lo = std::min(lo, end);
  hi = std::max(hi, end);
  // Interior samples are the only other extrema of a piecewise-linear motion.
  for (std::size_t i = 0; i < t_.size(); ++i) {
    if (t_[i] > t0 && t_[i] < t1) {
      lo = std::min(lo, x_[i]);
      hi = std::max(hi, x_[i]);
    }
  }
  return {lo, hi};
}

double SampledMotion::peak_speed(double t0, double t1) const {
  double peak = 0;
  for (std::size_t i = 1; i < t_.size(); ++i) {
    if (t_[i] <= t0 || t_[i - 1] >= t1) continue;  // segment outside [t0, t1]
    peak = std::max(peak, std::abs(x_[i] - x_[i - 1]) / (t_[i] - t_[i - 1]));
  }
  return peak;
}

}  // namespace erfinv_stage
