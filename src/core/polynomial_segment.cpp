#include "erfinv_stage/core/polynomial_segment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <boost/math/tools/roots.hpp>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {
// Speeds below this count as zero when judging monotonicity (rounding in chained segments).
constexpr double kSpeedTolerance = 1e-9;  // mm/s
}  // namespace

PolynomialSegment::PolynomialSegment(double t_begin, double duration, double x0, double v0,
                                     double a0, double jerk)
    : t_begin_(t_begin), duration_(duration), x0_(x0), v0_(v0), a0_(a0), jerk_(jerk) {
  require_finite("segment t_begin", t_begin);
  require_non_negative("segment duration", duration);
  require_finite("segment x0", x0);
  require_finite("segment v0", v0);
  require_finite("segment a0", a0);
  require_finite("segment jerk", jerk);
  // Extreme speeds: the ends and, for a cubic, the vertex of v(u) = v0 + a0 u + j u^2/2.
  double v_end = v0 + a0 * duration + 0.5 * jerk * duration * duration;
  double v_lo = std::min(v0, v_end), v_hi = std::max(v0, v_end);
  if (jerk != 0.0) {
    double u = -a0 / jerk;
    if (u > 0 && u < duration) {
      double v = v0 + a0 * u + 0.5 * jerk * u * u;
      v_lo = std::min(v_lo, v);
      v_hi = std::max(v_hi, v);
    }
  }
  if (v_lo < -kSpeedTolerance && v_hi > kSpeedTolerance)
    throw InvalidArgument("segment speed", v_lo,
                          "must not change sign within a segment (speed also reaches " +
                              number(v_hi) + " mm/s)");
  direction_ = v_hi > kSpeedTolerance ? 1 : (v_lo < -kSpeedTolerance ? -1 : 0);
}

PolynomialSegment PolynomialSegment::rest(double t_begin, double duration, double x) {
  return PolynomialSegment(t_begin, duration, x, 0.0, 0.0, 0.0);
}

TrajectoryState PolynomialSegment::state(double t) const {
  double u = std::clamp(t - t_begin_, 0.0, duration_);
  TrajectoryState s;
  s.t = t_begin_ + u;
  s.x = x0_ + u * (v0_ + u * (a0_ / 2 + u * jerk_ / 6));
  s.v = v0_ + u * (a0_ + u * jerk_ / 2);
  s.a = a0_ + u * jerk_;
  return s;
}

double PolynomialSegment::time_at(double x) const {
  if (direction_ == 0 || duration_ == 0.0) return t_begin_;
  const double x_end = state(t_end()).x;
  // Work in the direction of motion so that the distance d is >= 0.
  const double sgn = direction_;
  const double d = std::clamp(sgn * (x - x0_), 0.0, sgn * (x_end - x0_));
  if (d == 0.0) return t_begin_;
  if (jerk_ == 0.0) {
    // d = v u + a u^2 / 2, solved in the cancellation-free form u = 2 d / (v + sqrt(v^2 + 2 a d)).
    const double v = sgn * v0_, a = sgn * a0_;
    const double disc = std::max(0.0, v * v + 2 * a * d);
    const double denom = v + std::sqrt(disc);
    double u = denom > 0 ? 2 * d / denom : duration_;
    return t_begin_ + std::clamp(u, 0.0, duration_);
  }
  // Cubic: x(u) is monotone on [0, duration], so the end points bracket the root.
  auto f = [&](double u) { return sgn * (state(t_begin_ + u).x - x0_) - d; };
  double f_lo = -d, f_hi = f(duration_);
  if (f_hi <= 0) return t_end();
  std::uintmax_t max_iter = 200;
  // 1e-12 relative to the segment time is far below the 1 ns the step schedule needs.
  auto tol = [this](double a, double b) { return std::fabs(b - a) <= 1e-12 * (1.0 + duration_); };
  auto r = boost::math::tools::toms748_solve(f, 0.0, duration_, f_lo, f_hi, tol, max_iter);
  return t_begin_ + 0.5 * (r.first + r.second);
}

}  // namespace erfinv_stage

namespace erfinv_stage {

double PolynomialSegment::peak_speed() const {
  double peak = std::max(std::fabs(v0_), std::fabs(state(t_end()).v));
  if (jerk_ != 0.0) {
    const double u = -a0_ / jerk_;
    if (u > 0 && u < duration_) peak = std::max(peak, std::fabs(state(t_begin_ + u).v));
  }
  return peak;
}

double PolynomialSegment::peak_acceleration() const {
  return std::max(std::fabs(a0_), std::fabs(a0_ + jerk_ * duration_));
}

double PolynomialSegment::acceleration_squared_integral() const {
  // integral over [0, T] of (a0 + j u)^2 du
  const double T = duration_;
  return a0_ * a0_ * T + a0_ * jerk_ * T * T + jerk_ * jerk_ * T * T * T / 3;
}

}  // namespace erfinv_stage
