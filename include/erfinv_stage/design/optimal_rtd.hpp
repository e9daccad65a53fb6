// The optimal RTD: the exposure window's motion that minimises the predicted restoration error
// (restoration_error.hpp) within the stage's limits, flown like any other profile.
//
// Parameterisation (half window, mirrored): a crawl over [0, c] at speed v_0 (c = v_0 T, a
// near-rest at x_eps when v_0 is tiny: a stop), then n + 1 knots y_i = c + (gamma - c) i / n
// with speeds v_i (v_n = the entry speed), joined at constant acceleration (v^2 linear in y):
// positive linear-B-spline coefficients of v^2 over the window. Variables T and v_0 .. v_{n-1},
// and with free_entry v_n in [v_min, max(v_e, 4 gamma / tau)] too (the window may be entered
// slower than requested, at linear's constant speed, say, where v_min leaves little else; or at
// parabolic's stop-and-go speed, which it flies whatever v_e). NLopt's SLSQP with
// forward-difference gradients, from several starting shapes (a constant deceleration; a late
// stop at the acceleration bound; a box core; every fixed candidate at its own speeds: linear,
// parabolic and dwell lie in the family, so the optimum is never worse than those, and erfinv's
// and parabolic_rtd's speeds at the knots), then once more from the best.
// Constraints: the window lasts tau (equality); |acceleration| <= a on every segment (a_max, or
// without one the stop-and-go profiles' own v_e^2 / (2 gamma), at least parabolic's
// 8 gamma / tau^2 - so that with nothing binding the optimum is dwell wherever dwell exists);
// v_min <= v_i <= v_max. The approach and exit (a_max, j_max, travel) and t_f follow from the
// entry speed and are checked by planning the result (plan_capture).
// The result is the profile "optimal" (profile_factory.hpp): its samples go through the general
// RTD engine, so the step schedule, the PSF and the plan validation are those of any profile.
#pragma once

#include <string>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/design/restoration_error.hpp"

namespace erfinv_stage {

struct OptimalRtdRequest {
  // Geometry (x0, xf, x_eps, t0), the window (profile.tau, profile.gamma, profile.entry_speed
  // > 0; the name is ignored) and the stage limits (a_max, v_max, v_min, j_max, travel).
  CaptureRequest capture;
  double px_per_mm = 8.0;   // the PSF's scale
  double t_final_max = 0;   // s, the whole move's end; 0 = no limit
  RestorationModel model;   // noise, scene, RL settings: what is minimised
  int segments = 0;         // n; 0 = one per pixel of gamma, within [12, 40]
  // false: the window is entered at profile.entry_speed exactly. true: at any speed in
  // [v_min, max(profile.entry_speed, 4 gamma / tau)] within v_max (the window at
  // profile.entry_speed must still exist, so the errors are those of that speed; the
  // acceleration bound is that speed's).
  bool free_entry = false;
};

struct OptimalRtd {
  ProfileSpec spec;  // name "optimal", tau, gamma, table_y / table_value (half table)
  CapturePlan plan;  // spec planned with the request's geometry and limits
  ErrorPrediction predicted;  // of plan.profile's PSF
  double acceleration_bound = 0;  // the window's a, mm/s^2 (a_max or the default above)
  double entry_speed = 0;  // mm/s, the window's (profile.entry_speed, or below it: free_entry)
  std::string active;  // limits active at the optimum, e.g. "acceleration bound, rest"
  int evaluations = 0;  // predictor calls
};

// Throws InvalidArgument naming the binding limit and its nearest feasible value when no
// window fits (e.g. "entry_speed = 50 is invalid: with a_max = 300 mm/s^2 the window cannot
// slow down ...; largest feasible entry_speed = 42.43 mm/s"), or plan_capture's error for the
// approach and exit, or when t_f exceeds t_final_max.
OptimalRtd design_optimal_rtd(const OptimalRtdRequest& request);

}  // namespace erfinv_stage
