#include "poisson_tables.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace erfinv_stage {
namespace {

// The CDF of Poisson(m) over counts lo .. lo + cdf.size() - 1, and its guide table: guide[j] is
// the first index k with cdf[k] * size >= j, so no draw whose bucket is j has a smaller count.
struct Table {
  int lo = 0;
  std::vector<double> cdf;
  std::vector<int> guide;
};

Table make_table(int m) {
  Table t;
  if (m == 0) {
    t.cdf = {1.0};
    t.guide = {0};
    return t;
  }
  constexpr double kSmallest = 1e-20;
  const double mean = m;
  const double p_mode = std::exp(-mean + m * std::log(mean) - std::lgamma(m + 1.0));  // P(k = m)
  std::vector<double> below, above;  // P(m - 1), P(m - 2), ... and P(m + 1), P(m + 2), ...
  double p = p_mode;
  for (int k = m; k > 0; --k) {
    p *= k / mean;  // P(k - 1)
    if (p < kSmallest) break;
    below.push_back(p);
  }
  p = p_mode;
  for (int k = m;; ++k) {
    p *= mean / (k + 1);  // P(k + 1)
    if (p < kSmallest) break;
    above.push_back(p);
  }
  t.lo = m - static_cast<int>(below.size());
  std::vector<double> pmf(below.rbegin(), below.rend());
  pmf.push_back(p_mode);
  pmf.insert(pmf.end(), above.begin(), above.end());
  t.cdf.resize(pmf.size());
  double sum = 0;
  for (std::size_t k = 0; k < pmf.size(); ++k) t.cdf[k] = sum += pmf[k];
  for (double& c : t.cdf) c /= sum;
  t.cdf.back() = 1.0;
  const int n = static_cast<int>(t.cdf.size());
  t.guide.resize(n);
  int k = 0;
  for (int j = 0; j < n; ++j) {  // the same product as draw()'s bucket: no rounding gap
    while (t.cdf[k] * n < j) ++k;
    t.guide[j] = k;
  }
  return t;
}

const std::vector<Table>& tables() {
  static const std::vector<Table> all = [] {
    std::vector<Table> v;
    v.reserve(kPoissonTableMeans);
    for (int m = 0; m < kPoissonTableMeans; ++m) v.push_back(make_table(m));
    return v;
  }();
  return all;
}

double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }  // [0, 1)

int draw(const Table& t, std::mt19937_64& rng) {
  const double u = uniform(rng);
  const int size = static_cast<int>(t.cdf.size());
  int k = t.guide[std::min(static_cast<int>(u * size), size - 1)];
  while (t.cdf[k] <= u) ++k;  // ends: cdf.back() == 1 > u
  return t.lo + k;
}

}  // namespace

double poisson_table_count(double mean, std::mt19937_64& rng) {
  mean = std::clamp(mean, 0.0, std::nextafter(static_cast<double>(kPoissonTableMeans), 0.0));
  const std::vector<Table>& all = tables();
  const int m = static_cast<int>(mean);
  const double f = mean - m;
  int count = draw(all[m], rng);
  if (f > 0)
    for (int trials = draw(all[1], rng); trials > 0; --trials) count += uniform(rng) < f;
  return count;
}

}  // namespace erfinv_stage
