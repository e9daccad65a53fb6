#include "gaussian_rtd_solver.hpp"

#include <boost/math/constants/constants.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/math/tools/roots.hpp>
#include <boost/math/tools/toms748_solve.hpp>

#include <cmath>
#include <cstdint>
#include <limits>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

constexpr double kSeriesBelow = 1.0;  // u below which g(u) - 2 is summed as its series
const double kPi = boost::math::constants::pi<double>();

// sum_{n>=1} (2u^2)^n / (2n+1)!!, i.e. (g(u) - 2) / 2; every term is positive.
double half_excess_series(double u) {
  const double w = 2 * u * u;
  double term = 1.0, sum = 0.0;
  for (int n = 1; n < 200; ++n) {
    term *= w / (2 * n + 1);
    sum += term;
    if (term < 1e-18 * sum) break;
  }
  return sum;
}

void check_geometry(double gamma, double tau) {
  require_positive("gamma", gamma);
  require_positive("tau", tau);
}

}  // namespace

double gaussian_speed_excess(double u) {
  if (u < kSeriesBelow) return 2 * half_excess_series(u);
  return std::sqrt(kPi) * std::exp(u * u) * std::erf(u) / u - 2;
}

double log_gaussian_speed_excess(double u) {
  if (u < kSeriesBelow) return std::log(2 * half_excess_series(u));
  // log g = log sqrt(pi) + u^2 + log erf(u) - log u; then log(g - 2) = log g + log1p(-2/g).
  const double log_g = 0.5 * std::log(kPi) + u * u + std::log(std::erf(u)) - std::log(u);
  return log_g + std::log1p(-2 * std::exp(-log_g));
}

double gaussian_min_entry_speed(double gamma, double tau) {
  check_geometry(gamma, tau);
  return 2 * gamma / tau;
}

double solve_delta(double gamma, double tau, double entry_speed) {
  check_geometry(gamma, tau);
  require_finite("entry_speed", entry_speed);
  const double v_min = 2 * gamma / tau;
  // (g(u) - 2) / 2 = (v_e tau - 2 gamma) / (2 gamma), formed with one rounding so that entry
  // speeds just above the bound keep their digits.
  double target = std::fma(entry_speed, tau, -2 * gamma) / (2 * gamma);
  // v_e tau overflows (gamma 1e300, say) where the ratio v_e / v_min still holds.
  if (!std::isfinite(target)) target = entry_speed / v_min - 1;
  if (!(entry_speed > v_min) || !(target > 0))
    throw InvalidArgument("entry_speed", entry_speed,
                          "must be > 2 gamma / tau = " + number(v_min) + " mm/s (gamma = " +
                              number(gamma) + " mm, tau = " + number(tau) +
                              " s): a Gaussian RTD is fastest at its edges, so they must beat the mean speed",
                          v_min);
  const double log_target = std::log(2.0) + std::log(target);  // log(g - 2) at the root
  // Beyond u = kMaxGaussianU the bracket below overflows (v_e tau = inf once gave toms748 an
  // infinite end): refuse with the bound rather than solve.
  const double log_target_max = log_gaussian_speed_excess(kMaxGaussianU);
  if (!(log_target <= log_target_max)) {
    const double v_max = v_min * (1 + 0.5 * std::exp(log_target_max));
    throw InvalidArgument("entry_speed", entry_speed,
                          "must be <= " + number(v_max) + " mm/s, the Gaussian with delta = gamma / (" +
                              number(kMaxGaussianU) + " sqrt 2) (gamma = " + number(gamma) +
                              " mm, tau = " + number(tau) + " s); a narrower one underflows erfc",
                          v_max);
  }
  // Bracket from (2n+1)!! >= 3 n!:  2u^2/3 <= (g-2)/2 <= (exp(2u^2) - 1)/3.
  const double u_hi = std::sqrt(1.5 * target) * (1 + 1e-3);
  const double u_lo = std::sqrt(0.5 * std::log1p(3 * target)) * (1 - 1e-3);
  auto f = [&](double log_u) { return log_gaussian_speed_excess(std::exp(log_u)) - log_target; };
  double a = std::log(u_lo), b = std::log(u_hi);
  const double fa = f(a), fb = f(b);
  double log_u;
  if (fa >= 0) {
    log_u = a;
  } else if (fb <= 0) {
    log_u = b;
  } else {
    // Absolute tolerance on log u = relative tolerance on u (and on delta).
    auto tol = [](double x, double y) {
      return std::fabs(x - y) <= 4 * std::numeric_limits<double>::epsilon() *
                                      std::fmax(1.0, std::fmin(std::fabs(x), std::fabs(y)));
    };
    std::uintmax_t iters = 200;
    const auto r = boost::math::tools::toms748_solve(f, a, b, fa, fb, tol, iters);
    log_u = 0.5 * (r.first + r.second);
  }
  return gamma / (std::sqrt(2.0) * std::exp(log_u));
}

double gaussian_amplitude(double gamma, double tau, double delta) {
  check_geometry(gamma, tau);
  require_positive("delta", delta);
  return tau / (std::sqrt(2 * kPi) * delta * std::erf(gamma / (std::sqrt(2.0) * delta)));
}

double gaussian_entry_speed(double gamma, double tau, double delta) {
  const double a = gaussian_amplitude(gamma, tau, delta);
  const double u = gamma / (std::sqrt(2.0) * delta);
  return std::exp(u * u) / a;
}

}  // namespace erfinv_stage
