#include "rtd_shape_profile.hpp"

#include <boost/math/tools/minima.hpp>
#include <boost/math/tools/toms748_solve.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

constexpr int kCells = 256;   // uniform cells over [-gamma, gamma] (plus the shape's breakpoints)
constexpr int kProbes = 8;    // extra samples per cell when looking for extrema
// Maximises g on [a, b] from the sampled best point: Brent's method, kept only if better.
// Bounded iterations: Brent's method never converges on a NaN value (an infinite cell end
// once hung it, fuzz_plan_request).
template <class G>
double refine_max(G g, double a, double b, double best) {
  if (!(b > a) || !std::isfinite(a) || !std::isfinite(b)) return best;
  std::uintmax_t iters = 200;
  const auto r =
      boost::math::tools::brent_find_minima([&](double y) { return -g(y); }, a, b, 40, iters);
  return std::isnan(r.second) ? best : std::max(best, -r.second);
}

}  // namespace

RtdShapeProfile::RtdShapeProfile(std::shared_ptr<const RtdShape> shape, double tau, double gamma,
                                 double delta)
    : shape_(std::move(shape)), tau_(tau), gamma_(gamma), delta_(delta) {
  if (!shape_) throw InvalidArgument("rtd shape", NAN, "must not be null");
  require_positive("tau", tau);
  require_positive("gamma", gamma);

  // Cell edges: a uniform grid that holds 0 exactly, merged with the shape's kinks.
  // (Fraction first: gamma * 256 overflowed at gamma 4e307.)
  for (int i = 0; i <= kCells; ++i) grid_.push_back(gamma * ((2.0 * i - kCells) / kCells));
  for (double b : shape_->breakpoints())
    if (b > -gamma && b < gamma) grid_.push_back(b);
  std::sort(grid_.begin(), grid_.end());
  const double min_gap = 1e-12 * gamma;
  std::vector<double> merged{grid_.front()};
  for (std::size_t i = 1; i < grid_.size(); ++i)
    if (grid_[i] - merged.back() > min_gap) merged.push_back(grid_[i]);
  merged.back() = gamma;
  grid_ = std::move(merged);

  const auto f = [&](double y) { return shape_->value(y); };
  for (double y : grid_) {
    const double v = f(y);
    if (!(v > 0) || !std::isfinite(v))
      throw InvalidArgument(shape_->name() + " RTD shape at y = " + number(y) + " mm", v,
                            "must be finite and > 0 (a zero RTD means infinite speed)");
  }
  cumulative_.assign(grid_.size(), 0.0);
  for (std::size_t i = 0; i + 1 < grid_.size(); ++i)
    cumulative_[i + 1] = cumulative_[i] + shape_->integral(grid_[i], grid_[i + 1]);
  scale_ = tau / cumulative_.back();
  if (!std::isnormal(scale_))
    throw InvalidArgument("gamma", gamma,
                          "with tau = " + number(tau) + " s the RTD's scale tau / integral = " +
                              number(scale_) + " s/mm is out of a double's range: gamma or tau is too large or small");

  // Extremes of speed (1 / (scale f)) and |acceleration|, sampled inside every cell, refined.
  double f_min = std::numeric_limits<double>::infinity(), f_max = 0, a_max = 0;
  std::size_t i_fmin = 0, i_fmax = 0, i_amax = 0;
  for (std::size_t i = 0; i + 1 < grid_.size(); ++i) {
    const double h = grid_[i + 1] - grid_[i];
    for (int k = 0; k <= kProbes; ++k) {
      // Just inside each end (one-sided at kinks) and evenly between.
      const double w = k == 0 ? 1e-9 : (k == kProbes ? 1 - 1e-9 : double(k) / kProbes);
      const double y = grid_[i] + w * h;
      const double v = f(y), a = std::fabs(acceleration_at(y));
      if (v < f_min) f_min = v, i_fmin = i;
      if (v > f_max) f_max = v, i_fmax = i;
      if (a > a_max) a_max = a, i_amax = i;
    }
  }
  for (double y : grid_) f_min = std::min(f_min, f(y)), f_max = std::max(f_max, f(y));
  f_max = refine_max(f, grid_[i_fmax], grid_[i_fmax + 1], f_max);
  f_min = -refine_max([&](double y) { return -f(y); }, grid_[i_fmin], grid_[i_fmin + 1], -f_min);
  a_max = refine_max([&](double y) { return std::fabs(acceleration_at(y)); }, grid_[i_amax],
                     grid_[i_amax + 1], a_max);
  peak_speed_ = 1.0 / (scale_ * f_min);
  min_speed_ = 1.0 / (scale_ * f_max);
  peak_accel_ = a_max;

  // E^2 = integral xddot^2 dt = integral tau_r'^2 / tau_r^5 dy = integral f'^2 / f^5 dy / scale^3.
  double e2 = 0;
  for (std::size_t i = 0; i + 1 < grid_.size(); ++i)
    e2 += shape_->effort_integral(grid_[i], grid_[i + 1]);
  effort_ = std::sqrt(e2 / (scale_ * scale_ * scale_));
}

std::size_t RtdShapeProfile::cell_of(double y) const {
  const auto it = std::upper_bound(grid_.begin(), grid_.end(), y);
  const std::size_t i = it == grid_.begin() ? 0 : static_cast<std::size_t>(it - grid_.begin()) - 1;
  return std::min(i, grid_.size() - 2);
}

double RtdShapeProfile::partial(std::size_t cell, double y) const {
  return shape_->integral(grid_[cell], y);
}

double RtdShapeProfile::residence_cdf(double y) const {
  y = clamp_position(y);
  const std::size_t i = cell_of(y);
  return scale_ * (cumulative_[i] + partial(i, y));
}

double RtdShapeProfile::time_at(double y) const { return residence_cdf(y) - tau_ / 2; }

double RtdShapeProfile::residence_density(double y) const {
  return scale_ * shape_->value(clamp_position(y));
}

double RtdShapeProfile::position(double s) const {
  s = clamp_time(s);
  const double target = (s + tau_ / 2) / scale_;  // integral of f from -gamma to y(s)
  auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), target);
  std::size_t i = it == cumulative_.begin() ? 0 : static_cast<std::size_t>(it - cumulative_.begin()) - 1;
  i = std::min(i, grid_.size() - 2);
  const double rest = target - cumulative_[i];
  const auto f = [&](double y) { return partial(i, y) - rest; };
  const double fa = -rest, fb = cumulative_[i + 1] - target;
  if (fa >= 0) return grid_[i];
  if (fb <= 0) return grid_[i + 1];
  const double eps = 4 * std::numeric_limits<double>::epsilon() * gamma_;
  auto tol = [eps](double a, double b) { return std::fabs(a - b) <= eps; };
  std::uintmax_t iters = 100;
  const auto r = boost::math::tools::toms748_solve(f, grid_[i], grid_[i + 1], fa, fb, tol, iters);
  return 0.5 * (r.first + r.second);
}

double RtdShapeProfile::velocity(double s) const {
  return 1.0 / (scale_ * shape_->value(position(s)));
}

double RtdShapeProfile::acceleration_at(double y) const {
  // xddot = d(1/tau_r)/dt = -tau_r' / tau_r^3.
  const double v = shape_->value(y);
  return -shape_->slope(y) / (scale_ * scale_ * v * v * v);
}

double RtdShapeProfile::acceleration(double s) const { return acceleration_at(position(s)); }

double RtdShapeProfile::entry_speed() const { return 1.0 / (scale_ * shape_->value(-gamma_)); }

double RtdShapeProfile::entry_acceleration() const { return acceleration_at(-gamma_); }

}  // namespace erfinv_stage
