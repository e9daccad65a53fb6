#include "approach_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <boost/math/tools/roots.hpp>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/polynomial_segment.hpp"

namespace erfinv_stage {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Distances below this are treated as zero (cruises that would last < 1 ns at 1 mm/s).
constexpr double kTinyDistance = 1e-12;  // mm

// The phases of a speed change of size dv (> 0) from/to a state with zero acceleration:
// jerk phase t_j, constant-acceleration phase t_a, jerk phase t_j, with peak acceleration a_p.
struct SpeedChange {
  double t_j = 0, t_a = 0, a_p = 0, jerk = 0;
  double duration() const { return 2 * t_j + t_a; }
};

// The speed profile is point-symmetric about its midpoint, so its distance is the mean speed
// (v_from + v_to) / 2 times its duration.
SpeedChange shape(double dv, double available, const ApproachLimits& lim) {
  SpeedChange c;
  if (dv <= 0) return c;
  if (lim.a_max > 0 && lim.j_max > 0) {
    c.jerk = lim.j_max;
    if (dv >= lim.a_max * lim.a_max / lim.j_max) {  // reaches a_max: trapezoidal acceleration
      c.a_p = lim.a_max;
      c.t_j = lim.a_max / lim.j_max;
      c.t_a = dv / lim.a_max - c.t_j;
    } else {  // triangular acceleration
      c.a_p = std::sqrt(dv * lim.j_max);
      c.t_j = c.a_p / lim.j_max;
    }
  } else if (lim.a_max > 0) {
    c.a_p = lim.a_max;
    c.t_a = dv / lim.a_max;
  } else if (lim.j_max > 0) {
    // Spread over the whole distance: triangular acceleration with duration 2 t_j and
    // distance dv/2 * 2 t_j = available -> t_j = available / dv.
    c.t_j = available / dv;
    c.jerk = dv / (c.t_j * c.t_j);
    c.a_p = c.jerk * c.t_j;
    if (c.jerk > lim.j_max) {  // not allowed: the fastest change at j_max needs more distance
      c.jerk = lim.j_max;
      c.a_p = std::sqrt(dv * lim.j_max);
      c.t_j = c.a_p / lim.j_max;
    }
  } else {
    // Constant acceleration over the whole distance.
    c.a_p = dv * dv / (2 * available);
    c.t_a = dv / c.a_p;
  }
  return c;
}

std::string limits_text(const ApproachLimits& lim) {
  std::string s = lim.a_max > 0 ? "a_max = " + number(lim.a_max) + " mm/s^2" : "no a_max";
  if (lim.j_max > 0) s += ", j_max = " + number(lim.j_max) + " mm/s^3";
  return s;
}

void check_fits(double v, double distance, const ApproachLimits& lim, const char* side) {
  require_non_negative(std::string(side) + " distance", distance);
  const double needed = speed_change_distance(v, distance, lim);
  if (distance <= kTinyDistance || needed > distance * (1 + 1e-12) + kTinyDistance) {
    const double best = largest_speed_for_distance(distance, lim);
    throw InvalidArgument(
        "entry_speed", v,
        "changing speed between rest and " + number(v) + " mm/s with " + limits_text(lim) +
            " needs " + number(needed) + " mm but the " + side + " has " + number(distance) +
            " mm; largest feasible entry_speed = " + number(best) + " mm/s",
        best);
  }
}

// Appends the phases of a speed change starting at `s` (a = 0) toward v_to; sign = +1 speeds up.
TrajectoryState append_change(SegmentList& out, TrajectoryState s, const SpeedChange& c,
                              double sign) {
  auto add = [&](double duration, double a0, double jerk) {
    if (duration <= 0) return;
    auto seg = std::make_shared<PolynomialSegment>(s.t, duration, s.x, s.v, a0, jerk);
    s = seg->state(seg->t_end());
    out.push_back(std::move(seg));
  };
  if (c.jerk > 0) {
    add(c.t_j, 0.0, sign * c.jerk);
    add(c.t_a, sign * c.a_p, 0.0);
    add(c.t_j, sign * c.a_p, -sign * c.jerk);
  } else {
    add(c.t_a, sign * c.a_p, 0.0);
  }
  s.a = 0;
  return s;
}

}  // namespace

double speed_change_distance(double v, double available, const ApproachLimits& lim) {
  if (v <= 0) return 0.0;
  if (lim.a_max <= 0 && lim.j_max <= 0) return available;  // uses the distance it is given
  return 0.5 * v * shape(v, available, lim).duration();
}

double largest_speed_for_distance(double available, const ApproachLimits& lim) {
  if (!(available > 0)) return 0.0;
  if (lim.a_max <= 0 && lim.j_max <= 0) return kInf;
  if (lim.a_max > 0 && lim.j_max <= 0) return std::sqrt(2 * lim.a_max * available);
  if (lim.a_max <= 0) return std::cbrt(lim.j_max * available * available);  // v^1.5/sqrt(j) = D
  // S-curve: the distance rises strictly with v; bracket and solve d(v) = available.
  auto f = [&](double v) { return speed_change_distance(v, available, lim) - available; };
  // Both limits alone bound the speed from above (a jerk limit only lengthens the change). The
  // smaller one, so that a huge j_max (j D^2 = inf) gives toms748 no infinite end.
  double lo = 0, hi = std::min(std::cbrt(lim.j_max * available * available),
                               std::sqrt(2 * lim.a_max * available));
  if (!std::isfinite(hi))
    throw InvalidArgument("a_max", lim.a_max,
                          "with j_max = " + number(lim.j_max) + " mm/s^3 over " + number(available) +
                              " mm the speed bound sqrt(2 a_max distance) overflows: 2 a_max distance must "
                              "be <= 1.8e308 mm^2/s^2");
  for (int k = 0; k < 64 && f(hi) < 0; ++k) hi *= 2;  // rounding only
  std::uintmax_t iters = 200;
  auto r = boost::math::tools::toms748_solve(f, lo, hi, boost::math::tools::eps_tolerance<double>(48),
                                             iters);
  return r.first;  // the lower end keeps the speed feasible
}

TrajectoryState append_approach(SegmentList& out, double t, double x, double v, double distance,
                                const ApproachLimits& lim) {
  require_positive("entry_speed", v);
  check_fits(v, distance, lim, "approach (x_eps - gamma - x0)");
  const SpeedChange c = shape(v, distance, lim);
  TrajectoryState s;
  s.t = t;
  s.x = x;
  s = append_change(out, s, c, +1.0);
  s.v = v;  // the change ends exactly at v up to rounding; pin it
  return append_cruise(out, s.t, s.x, v, x + distance - s.x);
}

TrajectoryState append_exit(SegmentList& out, double t, double x, double v, double distance,
                            const ApproachLimits& lim) {
  require_positive("entry_speed", v);
  check_fits(v, distance, lim, "exit (xf - x_eps - gamma)");
  const SpeedChange c = shape(v, distance, lim);
  const double cruise = std::max(0.0, distance - speed_change_distance(v, distance, lim));
  TrajectoryState s = append_cruise(out, t, x, v, cruise);
  s = append_change(out, s, c, -1.0);
  s.v = 0;
  return s;
}

TrajectoryState append_cruise(SegmentList& out, double t, double x, double v, double distance) {
  TrajectoryState s;
  s.t = t;
  s.x = x;
  s.v = v;
  if (distance <= kTinyDistance) return s;
  require_positive("cruise speed", v);
  auto seg = std::make_shared<PolynomialSegment>(t, distance / v, x, v, 0.0, 0.0);
  out.push_back(seg);
  return seg->state(seg->t_end());
}

}  // namespace erfinv_stage
