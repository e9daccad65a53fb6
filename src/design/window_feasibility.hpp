// Which exposure windows a stage can fly at all (internal to design). From the entry speed v_e
// at y = -gamma, with |xddot| <= a and speeds within [v_lo, v_hi], the slowest and the fastest
// ways to reach x_eps bound the half window's duration; a window of duration tau exists iff
// fastest <= tau / 2 <= slowest. The RTD optimiser checks this first, so that infeasible limits
// give the usual error: the binding limit and the nearest feasible value.
#pragma once

#include "erfinv_stage/core/capture_planner.hpp"

namespace erfinv_stage {

// The window's acceleration bound: a_max, or without one the stop-and-go profiles' own need at
// this entry speed: dwell's v_e^2 / (2 gamma), at least parabolic's 8 gamma / tau^2 (the
// window's analogue of the approach planner's no-a_max policy, which spreads its speed change
// over the distance it has), plus 0.1 % for the crawl that stands for a rest. mm/s^2.
double window_acceleration_bound(const StageLimits& limits, double tau, double gamma,
                                 double entry_speed);

struct WindowBounds {
  double a = 0;     // mm/s^2, > 0
  double v_lo = 0;  // mm/s; 0: the carriage may stop
  double v_hi = 0;  // mm/s; 0: no limit
};

// Time from y = -gamma to x_eps: braking at a as early as possible to v_lo and crawling
// (infinite when it can stop, v_lo = 0), or accelerating at a to v_hi and cruising.
double slowest_half_window(double entry_speed, double gamma, const WindowBounds& b);
double fastest_half_window(double entry_speed, double gamma, const WindowBounds& b);

// Throws InvalidArgument naming the binding limit (entry_speed against v_max or v_min, a_max
// through the entry speed, v_min, v_max) and its nearest feasible value when no symmetric window
// of duration tau and half-length gamma entered at entry_speed fits the limits. `crawl` > 0 is
// the slowest speed the optimiser uses for a rest (its crawl takes a sliver of the window).
void require_feasible_window(double tau, double gamma, double entry_speed,
                             const StageLimits& limits, double crawl);

}  // namespace erfinv_stage
