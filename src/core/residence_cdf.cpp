#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/residence_time.hpp"

namespace erfinv_stage {

namespace {
// Neumaier's compensated sum: the running density adds and removes each interval's density,
// which may be large for short moves; without compensation the remainder would drift.
struct CompensatedSum {
  double sum = 0, c = 0;
  void add(double v) {
    const double s = sum + v;
    c += std::fabs(sum) >= std::fabs(v) ? (sum - s) + v : (v - s) + sum;
    sum = s;
  }
  double value() const { return sum + c; }
};
}  // namespace

ResidenceCdf::ResidenceCdf(const std::vector<double>& t, const std::vector<double>& x) {
  validate_samples(t, x);
  knots_ = x;
  std::sort(knots_.begin(), knots_.end());
  knots_.erase(std::unique(knots_.begin(), knots_.end()), knots_.end());
  const std::size_t m = knots_.size();
  std::vector<double> jump(m, 0.0);
  std::vector<CompensatedSum> density_change(m);
  const auto knot = [&](double v) {
    return static_cast<std::size_t>(std::lower_bound(knots_.begin(), knots_.end(), v) - knots_.begin());
  };
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const double dt = t[i + 1] - t[i];
    if (dt == 0) continue;
    const double lo = std::min(x[i], x[i + 1]), hi = std::max(x[i], x[i + 1]);
    if (lo == hi) {
      jump[knot(lo)] += dt;  // a rest: Dirac mass
    } else {
      const double rho = dt / (hi - lo);
      density_change[knot(lo)].add(rho);
      density_change[knot(hi)].add(-rho);
    }
  }
  at_knot_.assign(m, 0.0);
  density_.assign(m, 0.0);
  CompensatedSum rho;
  double f = 0;
  for (std::size_t k = 0; k < m; ++k) {
    if (k > 0) f += density_[k - 1] * (knots_[k] - knots_[k - 1]);
    f += jump[k];
    at_knot_[k] = f;
    rho.add(density_change[k].sum);
    rho.add(density_change[k].c);
    density_[k] = std::max(0.0, rho.value());
  }
}

double ResidenceCdf::operator()(double x) const {
  if (x < knots_.front()) return 0.0;
  if (x >= knots_.back()) return at_knot_.back();
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(knots_.begin(), knots_.end(), x) - knots_.begin()) - 1;
  return at_knot_[k] + density_[k] * (x - knots_[k]);
}

}  // namespace erfinv_stage
