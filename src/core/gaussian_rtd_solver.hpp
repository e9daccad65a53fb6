// The Gaussian RTD tau_r(y) = A exp(-y^2 / (2 delta^2)) on [-gamma, gamma] (docs/MATH.md §4): its
// amplitude A and the delta that makes the entry speed xdot(-gamma) equal v_e.
// With u = gamma / (sqrt2 delta) the entry-speed condition is v_e tau / gamma = g(u),
// g(u) = sqrt(pi) e^{u^2} erf(u) / u = 2 sum_n (2u^2)^n / (2n+1)!!, rising strictly from 2:
// a solution exists iff v_e > 2 gamma / tau, and it is unique.
#pragma once

namespace erfinv_stage {

// The steepest Gaussian the profiles take: u = gamma / (sqrt2 delta) <= 25. Beyond it erfc(u)
// underflows and the entry speed passes 1e270 x 2 gamma / tau.
constexpr double kMaxGaussianU = 25.0;

// g(u) - 2, by its series for small u (where erf(u)/u loses digits), in closed form above.
double gaussian_speed_excess(double u);
// log(g(u) - 2), finite where g(u) itself overflows (large u).
double log_gaussian_speed_excess(double u);

// The infimum of feasible entry speeds, 2 gamma / tau (the linear profile's speed), mm/s.
double gaussian_min_entry_speed(double gamma, double tau);

// delta (mm) with xdot(-gamma) = entry_speed. Bracketing toms748 on log u. Throws
// InvalidArgument naming entry_speed and the bound 2 gamma / tau (nearest feasible) when
// entry_speed <= 2 gamma / tau, naming the upper bound (u = kMaxGaussianU) when entry_speed is
// beyond it, and for NaN / non-positive gamma or tau.
double solve_delta(double gamma, double tau, double entry_speed);

// A = tau / (sqrt(2 pi) delta erf(gamma / (sqrt2 delta))), s/mm: the RTD integrates to tau.
double gaussian_amplitude(double gamma, double tau, double delta);

// The entry speed exp(gamma^2 / (2 delta^2)) / A of a given delta, mm/s (may be +inf).
double gaussian_entry_speed(double gamma, double tau, double delta);

}  // namespace erfinv_stage
