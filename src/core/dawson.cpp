#include "dawson.hpp"

#include <cmath>

namespace erfinv_stage {

namespace {

// Positive-term series D(x) = exp(-x^2) sum_n x^{2n+1} / (n! (2n+1)): no cancellation, so it
// keeps full relative precision for x >= 0 up to where the asymptotic series takes over.
double dawson_series(double x) {
  const double x2 = x * x;
  double p = x, sum = x;  // p = x^{2n+1} / n!
  for (int n = 1; n < 400; ++n) {
    p *= x2 / n;
    const double term = p / (2 * n + 1);
    sum += term;
    if (n > x2 && term < 1e-17 * sum) break;
  }
  return std::exp(-x2) * sum;
}

// D(x) ~ 1/(2x) sum_n (2n-1)!! / (2x^2)^n; its smallest term is ~exp(-x^2), so for x >= 7
// it is exact to double precision.
double dawson_asymptotic(double x) {
  const double r = 1.0 / (2 * x * x);
  double term = 1.0, sum = 1.0;
  for (int n = 1; n < 100; ++n) {
    const double next = term * (2 * n - 1) * r;
    if (next >= term) break;
    term = next;
    sum += term;
    if (term < 1e-17 * sum) break;
  }
  return sum / (2 * x);
}

}  // namespace

double dawson(double x) {
  if (std::isnan(x)) return x;
  const double a = std::fabs(x);
  const double d = a < 7.0 ? dawson_series(a) : dawson_asymptotic(a);
  return x < 0 ? -d : d;
}

double x_minus_dawson(double x) {
  if (std::isnan(x)) return x;
  const double a = std::fabs(x);
  double r;
  if (a < 0.5) {
    // x - D(x) = sum_{n>=1} (-1)^{n+1} 2^n x^{2n+1} / (2n+1)!!; the first term dominates.
    const double x2 = a * a;
    double term = a, sum = 0.0;
    for (int n = 1; n < 60; ++n) {
      term *= -2.0 * x2 / (2 * n + 1);
      sum -= term;
      if (std::fabs(term) < 1e-18 * std::fabs(sum)) break;
    }
    r = sum;
  } else {
    r = a - dawson(a);
  }
  return x < 0 ? -r : r;
}

}  // namespace erfinv_stage
