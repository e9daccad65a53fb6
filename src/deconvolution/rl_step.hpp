// The pointwise parts of one Richardson-Lucy iteration, shared by the row and the DFT engine:
// weighted data, the (damped) ratio data / reblurred estimate, and the multiplicative update.
#pragma once

#include <algorithm>
#include <cmath>

#include "erfinv_stage/deconvolution/rl_options.hpp"
#include "row_correlation.hpp"

namespace erfinv_stage {

// Guards the division as scikit-image does (it adds 1e-12 to the reblurred estimate).
constexpr float kRlDivisionEps = 1e-12f;
// Where H^T W is below this, no data constrains the pixel: it keeps its value.
constexpr float kRlMinScale = 1e-6f;

struct RlPointwise {
  float readout = 0;
  float damp22 = 0;  // deconvlucy's DAMPAR22 = dampar^2 / 2
  bool non_negative = true;
  explicit RlPointwise(const RlOptions& o)
      : readout(static_cast<float>(o.readout)),
        damp22(static_cast<float>(o.damping * o.damping / 2)),
        non_negative(o.non_negative) {}
};

// wdata = W (g + R), clamped at 0 for the non-negative model (deconvlucy's wI).
inline void rl_weighted_data(const float* g, const float* w, int n, const RlPointwise& p,
                             float* wdata) {
  for (int i = 0; i < n; ++i) {
    float v = (w ? w[i] : 1.f) * (g[i] + p.readout);
    wdata[i] = p.non_negative ? std::max(v, 0.f) : v;
  }
}

// ratio = wdata / (reblurred + R); with damping, pulled towards 1 where the Poisson deviance
// of the fit is below damp22 (deconvlucy's corelucy, gm = 10).
inline void rl_ratio(const float* reblurred, const float* wdata, int n, const RlPointwise& p,
                     float* ratio) {
  if (p.damp22 == 0) {
    for (int i = 0; i < n; ++i) ratio[i] = wdata[i] / (reblurred[i] + p.readout + kRlDivisionEps);
    return;
  }
  for (int i = 0; i < n; ++i) {
    const float yb = reblurred[i] + p.readout + kRlDivisionEps;
    const float q = wdata[i] / yb;
    const float dev = (wdata[i] > 0 ? wdata[i] * std::log(q) : 0.f) + yb - wdata[i];
    const float g = std::clamp(dev / p.damp22, 0.f, 1.f);
    const float g2 = g * g, g4 = g2 * g2, g8 = g4 * g4;
    const float G = g8 * g * (10.f - 9.f * g);
    ratio[i] = 1.f + G * (q - 1.f);
  }
}

// x_new = y * back / scale (scale may be null = 1), clamped at 0 for the non-negative model.
inline void rl_update(const float* y, const float* back, const float* scale, int n,
                      bool non_negative, float* x_new) {
  for (int i = 0; i < n; ++i) {
    float v;
    if (scale)
      v = scale[i] > kRlMinScale ? y[i] * back[i] / scale[i] : y[i];
    else
      v = y[i] * back[i];
    x_new[i] = non_negative ? std::max(v, 0.f) : v;
  }
}

// rl_ratio and rl_update through their vectorised forms where there is one (row_correlation.hpp:
// the same operations in the same order, so the same results).
inline void rl_ratio_vectorised(const float* reblurred, const float* wdata, int n,
                                const RlPointwise& p, float* ratio) {
  if (p.damp22 == 0)
    divide_offset(wdata, reblurred, p.readout, kRlDivisionEps, n, ratio);
  else
    rl_ratio(reblurred, wdata, n, p, ratio);
}
inline void rl_update_vectorised(const float* y, const float* back, const float* scale, int n,
                                 bool non_negative, float* x_new) {
  if (scale)
    update_scaled(y, back, scale, kRlMinScale, n, non_negative, x_new);
  else
    multiply_clamped(y, back, n, non_negative, x_new);
}

// ||a - b||_2 / ||b||_2 (0 when both are 0).
inline double rl_relative_change(const float* a, const float* b, int n) {
  double num = 0, den = 0;
  for (int i = 0; i < n; ++i) {
    const double d = static_cast<double>(a[i]) - b[i];
    num += d * d;
    den += static_cast<double>(b[i]) * b[i];
  }
  if (den == 0) return num == 0 ? 0 : INFINITY;
  return std::sqrt(num / den);
}

inline bool rl_all_finite(const float* x, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

}  // namespace erfinv_stage
