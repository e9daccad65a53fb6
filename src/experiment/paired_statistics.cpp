#include "erfinv_stage/experiment/paired_statistics.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <cmath>
#include <limits>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

SampleSummary summarize(const std::vector<double>& values) {
  SampleSummary s;
  s.n = values.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (s.n == 0) {
    s.mean = s.std = nan;
    return s;
  }
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / s.n;
  if (s.n < 2) {
    s.std = nan;
    return s;
  }
  double ss = 0;  // two-pass: exact for the small spreads of MSE values
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(ss / (s.n - 1));
  return s;
}

PairedTTest paired_t_test(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size())
    throw InvalidArgument("paired sample size", static_cast<double>(b.size()),
                          "must equal the first sample's size " + number(a.size()));
  if (a.size() < 2)
    throw InvalidArgument("paired sample size", static_cast<double>(a.size()),
                          "a paired t-test needs at least 2 pairs");
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    require_finite("paired sample value", a[i]);
    require_finite("paired sample value", b[i]);
    d[i] = a[i] - b[i];
  }
  const SampleSummary s = summarize(d);
  PairedTTest r;
  r.n = s.n;
  r.mean_difference = s.mean;
  r.std_difference = s.std;
  r.degrees_of_freedom = static_cast<double>(s.n - 1);
  if (s.std == 0) {
    // No spread: equal samples carry no evidence; a constant shift is certain.
    r.t = s.mean == 0 ? std::numeric_limits<double>::quiet_NaN()
                      : std::copysign(std::numeric_limits<double>::infinity(), s.mean);
    r.p_two_sided = s.mean == 0 ? 1.0 : 0.0;
    return r;
  }
  r.t = s.mean / (s.std / std::sqrt(static_cast<double>(s.n)));
  const boost::math::students_t dist(r.degrees_of_freedom);
  r.p_two_sided = 2.0 * boost::math::cdf(boost::math::complement(dist, std::fabs(r.t)));
  return r;
}

}  // namespace erfinv_stage
