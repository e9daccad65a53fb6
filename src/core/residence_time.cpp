#include "erfinv_stage/core/residence_time.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/resource_limits.hpp"

namespace erfinv_stage {

namespace {
constexpr double kMaxBins = static_cast<double>(limits::kResidenceBins);
}

double ResidenceTime::total() const { return std::accumulate(time.begin(), time.end(), 0.0); }

void validate_samples(const std::vector<double>& t, const std::vector<double>& x) {
  if (t.size() != x.size())
    throw InvalidArgument("number of positions", static_cast<double>(x.size()),
                          "must equal the number of times " + std::to_string(t.size()));
  if (t.size() < 2)
    throw InvalidArgument("number of samples", static_cast<double>(t.size()), "must be >= 2");
  for (std::size_t i = 0; i < t.size(); ++i) {
    require_finite("t[" + std::to_string(i) + "]", t[i]);
    require_finite("x[" + std::to_string(i) + "]", x[i]);
    if (i > 0 && t[i] < t[i - 1])
      throw InvalidArgument("t[" + std::to_string(i) + "]", t[i],
                            "must be >= t[" + std::to_string(i - 1) + "] = " + number(t[i - 1]) +
                                " s (times must not decrease)",
                            t[i - 1]);
  }
}

ResidenceTime residence_time(const std::vector<double>& t, const std::vector<double>& x,
                             double bin_width, double x_min) {
  validate_samples(t, x);
  require_positive("bin_width", bin_width);
  const auto [lo_it, hi_it] = std::minmax_element(x.begin(), x.end());
  const double data_min = *lo_it, data_max = *hi_it;
  if (std::isnan(x_min)) {
    x_min = data_min;
  } else {
    require_finite("x_min", x_min);
    if (x_min > data_min)
      throw InvalidArgument("x_min", x_min,
                            "must be <= the smallest position " + number(data_min) + " mm",
                            data_min);
  }
  const double span_bins = std::ceil((data_max - x_min) / bin_width);
  if (!(span_bins <= kMaxBins))
    throw InvalidArgument("bin_width", bin_width,
                          "gives " + number(span_bins) + " bins over [" + number(x_min) + ", " +
                              number(data_max) + "] mm; at most " + number(kMaxBins),
                          (data_max - x_min) / kMaxBins);
  std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(span_bins));
  if (x_min + n * bin_width < data_max) ++n;  // rounding: the largest position must fit

  ResidenceTime r;
  r.x_min = x_min;
  r.bin_width = bin_width;
  r.time.assign(n, 0.0);
  const auto bin_of = [&](double v) {
    const double k = std::floor((v - x_min) / bin_width);
    return static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(n - 1)));
  };
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const double dt = t[i + 1] - t[i];
    if (dt == 0) continue;
    const double lo = std::min(x[i], x[i + 1]), hi = std::max(x[i], x[i + 1]);
    const std::size_t b_lo = bin_of(lo), b_hi = bin_of(hi);
    if (b_lo == b_hi) {  // includes rests: all the time in one bin (a Dirac mass)
      r.time[b_lo] += dt;
      continue;
    }
    // Constant speed over the interval: time in each bin is proportional to the length in it.
    // The last bin takes the remainder so that the interval's time is kept exactly.
    double given = 0;
    for (std::size_t b = b_lo; b < b_hi; ++b) {
      const double a = std::max(lo, x_min + b * bin_width);
      const double e = std::min(hi, x_min + (b + 1) * bin_width);
      const double share = dt * std::max(0.0, e - a) / (hi - lo);
      r.time[b] += share;
      given += share;
    }
    r.time[b_hi] += dt - given;
  }
  return r;
}

}  // namespace erfinv_stage
