#include "rl_row_group.hpp"

#include <algorithm>

#include "lane_correlation.hpp"
#include "row_correlation.hpp"

namespace erfinv_stage {

bool group_solvable(const RowSetup& s, const RlOptions& o) {
  return !s.use_fft && !o.accelerate && o.stop_relative_change == 0;
}

RowGroupSolver::RowGroupSolver(const RowSetup& s, const RlOptions& o)
    : s_(s), o_(o), p_(o), ext_(s.n, s.left, s.c, s.boundary) {
  static_assert(L_ == kLanes, "one lane width");
  const std::size_t n = s.n, k = s.k, L = L_;
  x_.assign((n + k - 1) * L, 0.f);
  rpad_.assign((n + 2 * (k - 1)) * L, 0.f);  // the margins stay 0
  if (s.boundary != RlBoundary::Zero) full_.resize((n + k - 1) * L);
  reblur_.resize(n * L);
  back_.resize(n * L);
  wdata_.resize(n * L);
  tmp_.resize(n * L);
  if (s.need_scale) scale_.resize(n * L);
}

void RowGroupSolver::backward(const float* r, float* out) {
  const int n = s_.n, k = s_.k;
  if (r != lanes(rpad_, k - 1)) std::copy(r, r + std::size_t(n) * L_, lanes(rpad_, k - 1));
  if (s_.boundary == RlBoundary::Zero) {  // scikit-image's crop (offset c), as the row solver
    correlate_lanes(lanes(rpad_, s_.c), L_, n, s_.h.ptr<float>(), k, out, L_);
    return;
  }
  correlate_lanes(rpad_.data(), L_, n + k - 1, s_.h.ptr<float>(), k, full_.data(), L_);
  ext_.fold(full_.data(), out, L_);
}

int RowGroupSolver::solve(int rows, const float* const* g, const float* const* w,
                          const float* const* init, float* const* out, bool& cancelled) {
  const int n = s_.n, k = s_.k;
  const int nl = n * L_;
  interleave_rows(g, rows, n, tmp_.data());
  std::vector<float> wl;
  if (w[0]) {  // the pad lanes get weight 0: no data, they stay where they start
    wl.resize(nl);
    interleave_rows(w, rows, n, wl.data());
    rl_weighted_data(tmp_.data(), wl.data(), nl, p_, wdata_.data());
  } else {
    offset_clamped(tmp_.data(), p_.readout, nl, p_.non_negative, wdata_.data());
  }
  const float* scale = nullptr;
  if (s_.need_scale) {
    if (wl.empty()) wl.assign(nl, 1.f);
    backward(wl.data(), scale_.data());
    scale = scale_.data();
  }
  float* x = lanes(x_, s_.left);
  if (init[0])
    interleave_rows(init, rows, n, x);
  else
    std::fill(x, x + nl, s_.init_value);

  int it = 0;
  for (; it < o_.iterations; ++it) {
    if (o_.cancelled && o_.cancelled()) {
      cancelled = true;
      break;
    }
    ext_.fill_halo(x_.data(), L_);
    correlate_lanes(x_.data(), L_, n, s_.a.ptr<float>(), k, reblur_.data(), L_);
    float* ratio = lanes(rpad_, k - 1);  // written in place of the backward step's input
    rl_ratio_vectorised(reblur_.data(), wdata_.data(), nl, p_, ratio);
    backward(ratio, back_.data());
    rl_update_vectorised(x, back_.data(), scale, nl, o_.non_negative, x);
  }
  deinterleave_rows(x, rows, n, out);
  return it;
}

}  // namespace erfinv_stage
