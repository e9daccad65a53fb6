// A stage segment with constant jerk: x(u) = x0 + v0 u + a0 u^2/2 + j u^3/6, u = t - t_begin.
// Approach, cruise, exit and rest phases are all of this kind. It must be monotone in x (or at
// rest) over its duration; the constructor checks that, because time_at() relies on it.
#pragma once

#include "erfinv_stage/core/trajectory.hpp"

namespace erfinv_stage {

class PolynomialSegment : public TrajectorySegment {
 public:
  // Throws InvalidArgument for a non-finite state, a negative duration, or a segment whose speed
  // changes sign inside it (not monotone).
  PolynomialSegment(double t_begin, double duration, double x0, double v0, double a0 = 0.0,
                    double jerk = 0.0);
  // A rest of `duration` at x.
  static PolynomialSegment rest(double t_begin, double duration, double x);

  double t_begin() const override { return t_begin_; }
  double t_end() const override { return t_begin_ + duration_; }
  double duration() const { return duration_; }
  double jerk() const { return jerk_; }
  TrajectoryState state(double t) const override;
  int direction() const override { return direction_; }
  // Closed form up to quadratic; Boost toms748 on the cubic (bracketed by the end points).
  double time_at(double x) const override;
  bool in_exposure() const override { return false; }
  double peak_speed() const override;         // exact: ends and the vertex of v(u)
  double peak_acceleration() const override;  // exact: a is linear in u
  double acceleration_squared_integral() const override;  // exact

 private:
  double t_begin_, duration_, x0_, v0_, a0_, jerk_;
  int direction_;
};

}  // namespace erfinv_stage
