#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/profile_factory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <utility>

#include <boost/math/tools/roots.hpp>

#include "approach_planner.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/exposure_segment.hpp"
#include "erfinv_stage/core/polynomial_segment.hpp"

namespace erfinv_stage {

namespace {

// A window property as a function of one profile parameter; nullopt where no profile exists.
using Metric = std::function<std::optional<double>(double)>;

// Moving a parameter from `start` (where metric > bound) by factors of `step` until the metric
// fits the bound, then solving metric(p) = bound with toms748. Where the profile cannot be built
// (e.g. v_e <= 2 gamma / tau) the edge of the valid region is found by bisection first.
// Returns NaN when no value fits.
double boundary(const Metric& metric, double start, double step, double bound) {
  auto g = [&](double p) -> std::optional<double> {
    auto m = metric(p);
    if (!m || std::isnan(*m)) return std::nullopt;  // a NaN end would reach toms748
    return *m - bound;
  };
  double outside = start, inside = NAN;
  for (int k = 0; k < 200 && std::isnan(inside); ++k) {
    double p = outside * step;
    auto gp = g(p);
    if (!gp) {  // left the valid region: find its edge between `outside` and p
      double a = outside, b = p;  // a valid, b invalid
      for (int i = 0; i < 200; ++i) {
        double m = 0.5 * (a + b);
        if (m == a || m == b) break;
        (g(m) ? a : b) = m;
      }
      auto ga = g(a);
      if (!ga || *ga > 0) return NAN;
      inside = a;
      break;
    }
    if (*gp <= 0) inside = p;
    else outside = p;
  }
  if (std::isnan(inside)) return NAN;
  auto f = [&](double p) { return g(p).value_or(-bound); };
  std::uintmax_t iters = 200;
  double lo = std::min(inside, outside), hi = std::max(inside, outside);
  auto r = boost::math::tools::toms748_solve(f, lo, hi, boost::math::tools::eps_tolerance<double>(40),
                                             iters);
  // Report the end of the bracket on the feasible side.
  return (f(r.first) <= 0) ? r.first : r.second;
}

// Whether the profile's speeds follow the requested entry speed (erfinv, dwell, gaussian,
// parabolic_rtd) or only tau and gamma (linear, uniform, parabolic): asked of the profile itself.
bool uses_entry_speed(const ProfileSpec& spec) {
  if (!(spec.entry_speed > 0)) return false;
  ProfileSpec faster = spec;
  faster.entry_speed *= 1.25;
  try {
    return make_profile(faster)->entry_speed() != make_profile(spec)->entry_speed();
  } catch (const InvalidArgument&) {
    return false;
  }
}

// The parameter to vary for the nearest feasible value: the entry speed where the profile
// depends on it, delta when given instead, else tau (a longer exposure is gentler).
struct Knob {
  std::string name, unit;
  double value, step;
  std::function<void(ProfileSpec&, double)> set;
};

Knob knob_for(const ProfileSpec& spec) {
  if (uses_entry_speed(spec))
    return {"entry_speed", "mm/s", spec.entry_speed, 0.5,
            [](ProfileSpec& s, double v) { s.entry_speed = v; }};
  if (spec.delta > 0 && spec.entry_speed <= 0)
    return {"delta", "mm", spec.delta, 2.0, [](ProfileSpec& s, double v) { s.delta = v; }};
  return {"tau", "s", spec.tau, 2.0, [](ProfileSpec& s, double v) { s.tau = v; }};
}

// Throws when the window's `what` (peak speed or acceleration) exceeds `limit`, naming the
// nearest feasible value of the profile's knob.
void check_window(const ProfileSpec& spec, const ExposureProfile& profile, double value,
                  double limit, const std::string& what, const std::string& limit_name,
                  const std::string& unit, double (ExposureProfile::*get)() const) {
  if (limit <= 0 || value <= limit * (1 + 1e-12)) return;
  const Knob k = knob_for(spec);
  Metric metric = [&](double p) -> std::optional<double> {
    ProfileSpec s = spec;
    k.set(s, p);
    try {
      return (*make_profile(s).*get)();
    } catch (const InvalidArgument&) {
      return std::nullopt;
    }
  };
  const double best = boundary(metric, k.value, k.step, limit);
  std::string bound = "the " + profile.name() + " window's " + what + " " + number(value) + " " +
                      unit + " exceeds " + limit_name + " = " + number(limit) + " " + unit;
  bound += std::isnan(best) ? std::string("; no value of ") + k.name + " fits"
                            : "; " + std::string(k.step < 1 ? "largest" : "smallest") +
                                  " feasible " + k.name + " = " + number(best) + " " + k.unit;
  throw InvalidArgument(k.name, k.value, bound, best);
}

// Throws when the window's minimum speed is below v_min (a platform that must keep moving),
// naming the nearest feasible value of the profile's knob. Either direction may help (a lower
// entry speed raises erfinv's minimum, a shorter tau raises linear's), so both are tried.
void check_min_speed(const ProfileSpec& spec, const ExposureProfile& profile, double v_min) {
  if (v_min <= 0 || profile.min_speed() >= v_min * (1 - 1e-12)) return;
  const Knob k = knob_for(spec);
  Metric metric = [&](double p) -> std::optional<double> {
    ProfileSpec s = spec;
    k.set(s, p);
    try {
      return -make_profile(s)->min_speed();
    } catch (const InvalidArgument&) {
      return std::nullopt;
    }
  };
  double step = k.step, best = boundary(metric, k.value, step, -v_min);
  if (std::isnan(best)) {
    step = 1 / k.step;
    best = boundary(metric, k.value, step, -v_min);
  }
  std::string bound = "the " + profile.name() + " window's minimum speed " +
                      number(profile.min_speed()) + " mm/s is below v_min = " + number(v_min) +
                      " mm/s";
  bound += std::isnan(best) ? "; no value of " + k.name + " fits"
                            : "; " + std::string(step < 1 ? "largest" : "smallest") +
                                  " feasible " + k.name + " = " + number(best) + " " + k.unit;
  throw InvalidArgument(k.name, k.value, bound, best);
}

void check_request(const CaptureRequest& r) {
  require_finite("x0", r.x0);
  require_finite("xf", r.xf);
  require_finite("x_eps", r.x_eps);
  require_in_range("t0", r.t0, 0.0, kMaxStartTime);
  const StageLimits& l = r.limits;
  if (std::isnan(l.travel_min)) throw InvalidArgument("travel_min", l.travel_min, "must not be NaN");
  if (std::isnan(l.travel_max)) throw InvalidArgument("travel_max", l.travel_max, "must not be NaN");
  if (!(l.travel_min < l.travel_max))
    throw InvalidArgument("travel_min", l.travel_min,
                          "must be < travel_max = " + number(l.travel_max));
  require_non_negative("v_max", l.v_max);
  require_non_negative("a_max", l.a_max);
  require_non_negative("j_max", l.j_max);
  require_non_negative("v_min", l.v_min);
  if (l.v_max > 0 && l.v_min > l.v_max)
    throw InvalidArgument("v_min", l.v_min, "must be <= v_max = " + number(l.v_max) + " mm/s",
                          l.v_max);
  if (!(r.x0 < r.xf))
    throw InvalidArgument("xf", r.xf, "must be > x0 = " + number(r.x0) +
                                          " (the window runs in +x)");
  require_in_range("x0", r.x0, l.travel_min, l.travel_max);
  require_in_range("xf", r.xf, l.travel_min, l.travel_max);
}

}  // namespace

CapturePlan plan_capture(const CaptureRequest& request) {
  check_request(request);
  CapturePlan plan;
  plan.request = request;
  std::shared_ptr<const ExposureProfile> profile = make_profile(request.profile);  // checks tau, gamma, v_e
  plan.profile = profile;
  const double gamma = profile->gamma(), tau = profile->tau();
  const double x_in = request.x_eps - gamma, x_out = request.x_eps + gamma;
  if (x_in < request.x0) {
    const double lo = request.x0 + gamma, hi = request.xf - gamma;
    throw InvalidArgument("x_eps", request.x_eps,
                          "x_eps - gamma = " + number(x_in) + " must be >= x0 = " + number(request.x0) +
                              " (x_eps within [" + number(lo) + ", " + number(hi) + "])",
                          lo <= hi ? lo : NAN);
  }
  if (x_out > request.xf) {
    const double lo = request.x0 + gamma, hi = request.xf - gamma;
    throw InvalidArgument("x_eps", request.x_eps,
                          "x_eps + gamma = " + number(x_out) + " must be <= xf = " + number(request.xf) +
                              " (x_eps within [" + number(lo) + ", " + number(hi) + "])",
                          lo <= hi ? hi : NAN);
  }

  // The window itself must fit the stage limits, also with paper timing.
  const StageLimits& lim = request.limits;
  check_window(request.profile, *profile, profile->peak_speed(), lim.v_max, "peak speed", "v_max",
               "mm/s", &ExposureProfile::peak_speed);
  check_window(request.profile, *profile, profile->peak_acceleration(), lim.a_max,
               "peak acceleration", "a_max", "mm/s^2", &ExposureProfile::peak_acceleration);
  check_min_speed(request.profile, *profile, lim.v_min);

  const double d_in = x_in - request.x0, d_out = request.xf - x_out;
  SegmentList segs;
  TrajectoryState s;
  if (request.paper_timing) {
    // The paper's model: constant v_e from x0 and after the window (an instant start; not
    // executable by a real stage, kept to reproduce Table I).
    const double v = request.profile.entry_speed > 0 ? request.profile.entry_speed
                                                     : profile->entry_speed();
    require_positive("entry_speed", v);
    s = append_cruise(segs, request.t0, request.x0, v, d_in);
    plan.t_center = s.t + tau / 2;
    segs.push_back(std::make_shared<ExposureSegment>(profile, plan.t_center, request.x_eps));
    s = append_cruise(segs, plan.t_center + tau / 2, x_out, v, d_out);
  } else {
    const double v_e = profile->entry_speed();
    if (lim.v_max > 0 && v_e > lim.v_max)  // already covered by the window peak speed
      throw InvalidArgument("entry_speed", v_e, "must be <= v_max = " + number(lim.v_max),
                            lim.v_max);
    const ApproachLimits al{lim.a_max, lim.j_max};
    // Both sides must fit; report the bound of the tighter side.
    const double best = std::min(largest_speed_for_distance(d_in, al),
                                 largest_speed_for_distance(d_out, al));
    try {
      s = append_approach(segs, request.t0, request.x0, v_e, d_in, al);
      plan.t_center = s.t + tau / 2;
      segs.push_back(std::make_shared<ExposureSegment>(profile, plan.t_center, request.x_eps));
      s = append_exit(segs, plan.t_center + tau / 2, x_out, v_e, d_out, al);
    } catch (const InvalidArgument& e) {
      if (e.parameter() != "entry_speed" || std::isnan(e.nearest_feasible())) throw;
      if (uses_entry_speed(request.profile)) throw InvalidArgument(e.parameter(), e.value(), e.bound(), best);
      // The entry speed follows from tau (linear, parabolic) or delta: name that knob instead.
      const Knob k = knob_for(request.profile);
      Metric speed = [&](double p) -> std::optional<double> {
        ProfileSpec s = request.profile;
        k.set(s, p);
        try {
          return make_profile(s)->entry_speed();
        } catch (const InvalidArgument&) {
          return std::nullopt;
        }
      };
      const double k_best = boundary(speed, k.value, k.step, best);
      throw InvalidArgument(k.name, k.value,
                            e.bound() + "; the " + profile->name() + " entry speed follows from " +
                                k.name + ": " + (k.step < 1 ? "largest" : "smallest") +
                                " feasible " + k.name + " = " + number(k_best) + " " + k.unit,
                            k_best);
    }
  }
  plan.move = Trajectory(std::move(segs));
  plan.exposure_start = plan.t_center - tau / 2;
  plan.exposure_end = plan.t_center + tau / 2;
  plan.t_final = plan.move.t_end();
  plan.peak_speed_window = profile->peak_speed();
  plan.peak_accel_window = profile->peak_acceleration();
  plan.peak_speed = plan.move.peak_speed();
  plan.peak_accel = plan.move.peak_acceleration();
  plan.entry_accel = profile->entry_acceleration();
  plan.control_effort = profile->control_effort();
  plan.control_effort_move = plan.move.control_effort();
  plan.executable = !request.paper_timing;
  // A plan is feasible only if every figure is a number: a degenerate request (the bounds
  // above let through) must fail here, not print NaN as "feasible".
  const std::pair<const char*, double> figures[] = {
      {"t_final", plan.t_final},       {"t_center", plan.t_center},
      {"peak_speed", plan.peak_speed}, {"peak_accel", plan.peak_accel},
      {"control_effort", plan.control_effort}, {"control_effort_move", plan.control_effort_move}};
  for (const auto& [name, v] : figures)
    if (!std::isfinite(v))
      throw InvalidArgument(name, v, "is not finite: the request is numerically degenerate (" +
                                         request.profile.name + ", tau " + number(request.profile.tau) +
                                         " s, gamma " + number(request.profile.gamma) + " mm)");
  return plan;
}

}  // namespace erfinv_stage
