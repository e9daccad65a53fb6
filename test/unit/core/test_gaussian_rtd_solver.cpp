// The delta solver and the Gaussian amplitude against docs/MATH.md §14, the equation's residual
// in long double, and an independent 50-digit solve.
#include <gtest/gtest.h>

#include <boost/math/special_functions/erf.hpp>
#include <boost/math/tools/toms748_solve.hpp>
#include <boost/multiprecision/cpp_bin_float.hpp>

#include <cmath>
#include <random>

#include "erfinv_stage/core/errors.hpp"
#include "gaussian_rtd_solver.hpp"

using namespace erfinv_stage;

namespace {

struct Reference {
  double gamma, v_e, delta, a, inv_a;
};
// docs/MATH.md §14 reference values, tau = 0.5.
const Reference kTable[] = {
    {3, 15, 3.705629, 0.092519, 10.8086}, {3, 25, 2.085505, 0.112564, 8.8838},
    {3, 50, 1.528256, 0.137340, 7.2812},  {3, 100, 1.274788, 0.159440, 6.2719},
    {2, 50, 0.908308, 0.225857, 4.4276},  {5, 50, 3.130463, 0.071612, 13.9641},
};

// (g(u) - 2) / 2 in long double: series below 1, closed form above.
long double half_excess_ld(long double u) {
  if (u < 1) {
    const long double w = 2 * u * u;
    long double term = 1, sum = 0;
    for (int n = 1; n < 200; ++n) {
      term *= w / (2 * n + 1);
      sum += term;
      if (term < 1e-22L * sum) break;
    }
    return sum;
  }
  return (std::sqrt(3.14159265358979323846264338327950288L) * std::exp(u * u) * std::erf(u) / u - 2) / 2;
}

}  // namespace

TEST(GaussianRtdSolver, MatchesMathMdTable) {
  for (const auto& r : kTable) {
    SCOPED_TRACE(testing::Message() << "gamma " << r.gamma << " v_e " << r.v_e);
    const double delta = solve_delta(r.gamma, 0.5, r.v_e);
    EXPECT_NEAR(delta, r.delta, 5e-7);
    const double a = gaussian_amplitude(r.gamma, 0.5, delta);
    EXPECT_NEAR(a, r.a, 5e-7);
    EXPECT_NEAR(1 / a, r.inv_a, 5e-5);
    EXPECT_NEAR(gaussian_entry_speed(r.gamma, 0.5, delta), r.v_e, 1e-10 * r.v_e);
  }
}

TEST(GaussianRtdSolver, SpeedExcessSeriesMeetsClosedForm) {
  // Both branches of g(u) - 2 agree where they meet, and the series is 4u^2/3 for small u.
  const double below = gaussian_speed_excess(std::nextafter(1.0, 0.0));
  const double at = gaussian_speed_excess(1.0);
  EXPECT_NEAR(below, at, 1e-14 * at);
  EXPECT_NEAR(gaussian_speed_excess(1e-4), 4e-8 / 3 * (1 + 0.4 * 1e-8), 1e-22);
  EXPECT_NEAR(std::exp(log_gaussian_speed_excess(3.0)), gaussian_speed_excess(3.0),
              1e-13 * gaussian_speed_excess(3.0));
  EXPECT_TRUE(std::isfinite(log_gaussian_speed_excess(40.0)));  // g itself overflows there
}

TEST(GaussianRtdSolver, RejectsEntrySpeedAtOrBelowTheLinearSpeed) {
  try {
    solve_delta(3, 0.5, 12);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.parameter(), "entry_speed");
    EXPECT_EQ(e.value(), 12);
    EXPECT_DOUBLE_EQ(e.nearest_feasible(), 12);
    EXPECT_NE(std::string(e.what()).find("must be > 2 gamma / tau = 12 mm/s"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(solve_delta(3, 0.5, 11.999), InvalidArgument);
  EXPECT_THROW(solve_delta(3, 0.5, -50), InvalidArgument);
  EXPECT_THROW(solve_delta(3, 0.5, NAN), InvalidArgument);
  EXPECT_THROW(solve_delta(3, 0.5, INFINITY), InvalidArgument);
  EXPECT_THROW(solve_delta(3, 0.0, 50), InvalidArgument);
  EXPECT_THROW(solve_delta(3, -0.5, 50), InvalidArgument);
  EXPECT_THROW(solve_delta(0, 0.5, 50), InvalidArgument);
  EXPECT_THROW(solve_delta(NAN, 0.5, 50), InvalidArgument);
  EXPECT_THROW(gaussian_amplitude(3, 0.5, 0), InvalidArgument);
  EXPECT_THROW(gaussian_amplitude(3, 0.5, NAN), InvalidArgument);
  try {
    solve_delta(3, 0, 50);
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.parameter(), "tau");
  }
}

// Thousands of random (gamma, tau, v_e) from 2 gamma/tau (1 + 1e-5) to 1e4 mm/s: the long
// double residual of (g(u) - 2)/2 = (v_e tau - 2 gamma)/(2 gamma) bounds delta's relative error
// (d log(g-2) / d log u >= 2).
TEST(GaussianRtdSolver, PropertyResidualAcrossTheRange) {
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> log_gamma(std::log(0.2), std::log(20.0));
  std::uniform_real_distribution<double> log_tau(std::log(0.01), std::log(5.0));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int tested = 0;
  double worst = 0;
  for (int i = 0; i < 5000; ++i) {
    const double gamma = std::exp(log_gamma(rng)), tau = std::exp(log_tau(rng));
    const double v_lo = 2 * gamma / tau * (1 + 1e-5), v_hi = 1e4;
    if (v_lo >= v_hi) continue;
    // Log-uniform in v_e - 2 gamma/tau, so the edge near the bound is covered too.
    const double ex_lo = std::log(v_lo - 2 * gamma / tau), ex_hi = std::log(v_hi - 2 * gamma / tau);
    const double v_e = i == 0 ? v_lo : 2 * gamma / tau + std::exp(ex_lo + unit(rng) * (ex_hi - ex_lo));
    const double delta = solve_delta(gamma, tau, v_e);
    ASSERT_TRUE(std::isfinite(delta) && delta > 0);
    const long double u = static_cast<long double>(gamma) / (std::sqrt(2.0L) * delta);
    const long double target =
        (static_cast<long double>(v_e) * tau - 2.0L * gamma) / (2.0L * gamma);
    const long double rel = std::fabs(std::log(half_excess_ld(u) / target));
    worst = std::max(worst, static_cast<double>(rel));
    ASSERT_LT(rel, 2e-10) << "gamma " << gamma << " tau " << tau << " v_e " << v_e;
    ++tested;
  }
  EXPECT_GT(tested, 4000);
  RecordProperty("worst_log_residual", std::to_string(worst));
}

// An independent solve in 50 decimal digits (bisection on g(u) = v_e tau / gamma itself).
TEST(GaussianRtdSolver, AgreesWithFiftyDigitSolve) {
  using Big = boost::multiprecision::cpp_bin_float_50;
  const double cases[][3] = {  // gamma, tau, v_e
      {3, 0.5, 12 * (1 + 1e-5)}, {3, 0.5, 12.001}, {3, 0.5, 15},  {3, 0.5, 50},
      {3, 0.5, 1e4},            {0.2, 5, 1e4},     {20, 0.01, 4000.1}, {1, 1, 2.5}};
  for (const auto& c : cases) {
    const double gamma = c[0], tau = c[1], v_e = c[2];
    SCOPED_TRACE(testing::Message() << gamma << " " << tau << " " << v_e);
    const Big r = Big(v_e) * Big(tau) / Big(gamma);
    const Big sqrt_pi = sqrt(boost::math::constants::pi<Big>());
    auto g = [&](const Big& u) { return sqrt_pi * exp(u * u) * boost::math::erf(u) / u; };
    Big lo = 1e-6, hi = 10;
    for (int k = 0; k < 200; ++k) {
      const Big mid = (lo + hi) / 2;
      (g(mid) < r ? lo : hi) = mid;
    }
    const Big delta_ref = Big(gamma) / (sqrt(Big(2)) * lo);
    const double delta = solve_delta(gamma, tau, v_e);
    const double rel = static_cast<double>(abs(Big(delta) - delta_ref) / delta_ref);
    EXPECT_LT(rel, 1e-10);
  }
}

// Fuzz finding (fuzz_plan_request): at gamma 1e300 the product v_e tau overflowed, the bracket
// got an infinite end, and toms748 threw std::domain_error ("a and b out of order: a=inf").
// The ratio v_e / (2 gamma / tau) is still finite there; an entry speed beyond the steepest
// Gaussian (u = 25) is refused naming entry_speed and the bound.
TEST(GaussianRtdSolver, HugeValuesGiveTheBoundNotABoostError) {
  double delta = NAN;
  EXPECT_NO_THROW(delta = solve_delta(1e300, 1e10, 1e300));  // ratio 5e9: u about 4.8
  EXPECT_TRUE(std::isfinite(delta) && delta > 0) << delta;
  EXPECT_NEAR(gaussian_entry_speed(1e300, 1e10, delta) / 1e300, 1.0, 1e-9);
  for (const double v_e : {1e300, 1.7e308}) {
    try {
      solve_delta(1, 1, v_e);
      ADD_FAILURE() << "accepted v_e = " << v_e;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.parameter(), "entry_speed");
      EXPECT_GT(e.nearest_feasible(), 1e270);
      EXPECT_LT(e.nearest_feasible(), 1e272);
      EXPECT_NE(std::string(e.what()).find("must be <="), std::string::npos) << e.what();
    }
  }
}
