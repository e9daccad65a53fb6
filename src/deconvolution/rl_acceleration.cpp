#include "rl_acceleration.hpp"

#include <algorithm>
#include <cmath>

namespace erfinv_stage {

VectorAcceleration::VectorAcceleration(int n) { resize(n); }

void VectorAcceleration::resize(int n) {
  n_ = n;
  x_prev_.assign(n, 0.f);
  g1_.assign(n, 0.f);
  g2_.assign(n, 0.f);
  reset();
}

void VectorAcceleration::reset() {
  history_ = 0;
  lambda_ = 0;
}

void VectorAcceleration::predict(const float* x, float* y, bool non_negative) {
  lambda_ = 0;
  if (history_ >= 2) {
    double num = 0, den = 0;
    for (int i = 0; i < n_; ++i) {
      num += static_cast<double>(g1_[i]) * g2_[i];
      den += static_cast<double>(g2_[i]) * g2_[i];
    }
    const double l = num / (den + 1e-30);
    lambda_ = std::isfinite(l) ? std::clamp(l, 0.0, 1.0) : 0.0;  // stability, as deconvlucy
  }
  const float l = static_cast<float>(lambda_);
  for (int i = 0; i < n_; ++i) {
    const float v = x[i] + l * (x[i] - x_prev_[i]);
    y[i] = non_negative ? std::max(v, 0.f) : v;
  }
}

void VectorAcceleration::record(const float* x, const float* y, const float* x_new) {
  g2_.swap(g1_);
  for (int i = 0; i < n_; ++i) {
    g1_[i] = x_new[i] - y[i];
    x_prev_[i] = x[i];
  }
  ++history_;
}

}  // namespace erfinv_stage
