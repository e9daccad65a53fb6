#include "erfinv_stage/experiment/rank_correlation.hpp"

// Boost 1.74's bivariate_statistics calls an unqualified sqrt: the C header declares ::sqrt.
#include <math.h>

#include <boost/math/statistics/bivariate_statistics.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

std::vector<double> average_ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double r = 0.5 * (i + j) + 1;  // ranks i+1 .. j+1 averaged
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = r;
    i = j + 1;
  }
  return rank;
}

double spearman_rank_correlation(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size())
    throw InvalidArgument("rank correlation sample size", double(b.size()),
                          "must equal the other sample's " + std::to_string(a.size()));
  if (a.size() < 3) throw InvalidArgument("rank correlation pairs", double(a.size()), "must be >= 3");
  for (std::size_t i = 0; i < a.size(); ++i) {
    require_finite("rank correlation value a[" + std::to_string(i) + "]", a[i]);
    require_finite("rank correlation value b[" + std::to_string(i) + "]", b[i]);
  }
  const auto ra = average_ranks(a), rb = average_ranks(b);
  const auto constant = [](const std::vector<double>& r) {
    return std::all_of(r.begin(), r.end(), [&](double x) { return x == r.front(); });
  };
  if (constant(ra) || constant(rb))
    throw InvalidArgument("rank correlation sample", 0.0, "must not be constant (no order)");
  return boost::math::statistics::correlation_coefficient(ra, rb);
}

}  // namespace erfinv_stage
