#include "knot_window.hpp"

#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

KnotWindow::KnotWindow(double gamma, int segments)
    : gamma_(gamma), n_(segments), v_(segments + 1, 1.0), time_(segments + 1, 0.0) {
  require_positive("gamma", gamma);
  require_at_least("segments", segments, 1);
}

void KnotWindow::set(const std::vector<double>& x) {
  if (x.size() != static_cast<std::size_t>(n_ + 2))
    throw InvalidArgument("knot window variables", double(x.size()),
                          "must be " + std::to_string(n_ + 2));
  crawl_time_ = std::max(0.0, x[0]);
  for (int i = 0; i <= n_; ++i) v_[i] = x[1 + i];
  c_ = std::min(v_[0] * crawl_time_, gamma_);
  time_[0] = crawl_time_;
  const double h = (gamma_ - c_) / n_;
  for (int i = 0; i < n_; ++i) time_[i + 1] = time_[i] + 2 * h / (v_[i] + v_[i + 1]);
}

double KnotWindow::acceleration(int i) const {
  const double h = (gamma_ - c_) / n_;
  return (v_[i + 1] * v_[i + 1] - v_[i] * v_[i]) / (2 * h);
}

double KnotWindow::from_centre(double u) const {
  if (u <= c_) return u / v_[0];
  const double h = (gamma_ - c_) / n_;
  const int i = std::min(n_ - 1, static_cast<int>((u - c_) / h));
  const double d = u - knot(i);
  // v(u)^2 is linear on the segment; the time over d is 2 d / (v_i + v(u)).
  const double vu = std::sqrt(std::max(0.0, v_[i] * v_[i] + 2 * acceleration(i) * d));
  return time_[i] + 2 * d / (v_[i] + vu);
}

double KnotWindow::cdf(double y) const {
  const double u = std::min(std::fabs(y), gamma_);
  return y < 0 ? half_time() - from_centre(u) : half_time() + from_centre(u);
}

ProfileSpec KnotWindow::spec(double tau) const {
  ProfileSpec s;
  s.name = "optimal";
  s.tau = tau;
  s.gamma = gamma_;
  s.table_y.push_back(0.0);
  s.table_value.push_back(1 / v_[0]);
  const int first = c_ > 1e-9 * gamma_ ? 0 : 1;  // y_0 = c: a knot of its own when wide enough
  for (int i = first; i <= n_; ++i) {
    s.table_y.push_back(i == n_ ? gamma_ : knot(i));
    s.table_value.push_back(1 / v_[i]);
  }
  return s;
}

}  // namespace erfinv_stage
