// Biggs & Andrews (1997) vector extrapolation of Richardson-Lucy, as in MATLAB's deconvlucy:
//   y_k = max(0, x_k + lambda (x_k - x_k-1)),  lambda = <g_k-1, g_k-2> / <g_k-2, g_k-2>
// clamped to [0, 1], where g_k = x_k+1 - y_k is the change the RL step made. The engines fall
// back to a plain step (lambda = 0, history cleared) when an extrapolated step is not finite.
#pragma once

#include <vector>

namespace erfinv_stage {

class VectorAcceleration {
 public:
  explicit VectorAcceleration(int n = 0);
  void resize(int n);
  // Forgets the history: the next predict() returns x itself.
  void reset();
  // y = the point the next RL step starts from.
  void predict(const float* x, float* y, bool non_negative);
  // After the RL step from y (predicted at x) gave x_new.
  void record(const float* x, const float* y, const float* x_new);
  double lambda() const { return lambda_; }

 private:
  int n_ = 0;
  int history_ = 0;
  double lambda_ = 0;
  std::vector<float> x_prev_, g1_, g2_;
};

}  // namespace erfinv_stage
