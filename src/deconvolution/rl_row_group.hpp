// The row engine's setup, and its solver for kLanes rows at once: the rows interleaved lane by
// lane (lane_correlation.hpp), every pointwise step run on all lanes together. Each lane does
// exactly what a single-row solve does, in the same order, whatever rows share its group; the
// group solver covers the plain iteration (no extrapolation, no stopping rule, direct
// correlation), which is where the time goes; the rest stays per row.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "erfinv_stage/deconvolution/rl_options.hpp"
#include "rl_boundary.hpp"
#include "rl_step.hpp"

namespace erfinv_stage {

struct RowSetup {
  int n, k, c, left;  // row length, taps, kernel centre, left halo of the forward extension
  RlBoundary boundary;
  float init_value;   // the start when the problem has no init image
  bool use_fft;
  bool need_scale;
  cv::Mat a;          // kernel reversed: the forward model as a correlation
  cv::Mat h;          // kernel as is: the backward (adjoint) step as a correlation
};

// Whether solve_group applies to these options.
bool group_solvable(const RowSetup& s, const RlOptions& o);

class RowGroupSolver {
 public:
  RowGroupSolver(const RowSetup& s, const RlOptions& o);
  // rows (<= kLanes) consecutive rows: g[r], w[r] / init[r] (null when absent), out[r].
  // Returns the iterations run; sets `cancelled` when the cancel flag stopped it.
  int solve(int rows, const float* const* g, const float* const* w, const float* const* init,
            float* const* out, bool& cancelled);

 private:
  void backward(const float* r, float* out);  // out = H^T r, r and out interleaved
  float* lanes(std::vector<float>& v, int at) { return v.data() + std::size_t(at) * L_; }

  static constexpr int L_ = 16;
  const RowSetup& s_;
  const RlOptions& o_;
  RlPointwise p_;
  RowExtension ext_;
  // x: the estimate inside its extension (left halo, n, c); rpad: the ratio inside k - 1 zeros
  // on each side; full: H^T's extended result before the fold (non-zero boundaries).
  std::vector<float> x_, rpad_, full_, reblur_, back_, wdata_, scale_, tmp_;
};

}  // namespace erfinv_stage
