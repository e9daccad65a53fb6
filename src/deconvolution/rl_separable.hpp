// The 2-D engine's path for a separable (rank-1) PSF, K = col * row^T (a Gaussian, a box):
// the forward model and its adjoint as a row pass and a column pass of direct, vectorised
// correlation, threaded over rows. Same interface and boundary handling as the DFT model, plus
// the two fused steps of an iteration (the pointwise step applied to each band of the column
// pass while it is in cache): bit for bit the unfused sequence.
#pragma once

#include <opencv2/core.hpp>

#include "erfinv_stage/deconvolution/rl_options.hpp"
#include "rl_boundary.hpp"
#include "rl_step.hpp"

namespace erfinv_stage {

// True when kernel (CV_32FC1) equals col * row (col: kh x 1, row: 1 x kw, both >= 0) to
// 1e-6 of its peak; fills col and row.
bool separate_kernel(const cv::Mat& kernel, cv::Mat& col, cv::Mat& row);

class SeparableModel {
 public:
  SeparableModel(cv::Size image, const cv::Mat& col, const cv::Mat& row, RlBoundary boundary);
  void forward(const cv::Mat& u, cv::Mat& reblurred);  // H u
  void backward(const cv::Mat& r, cv::Mat& back);      // H^T r
  // ratio = rl_ratio(H u, wdata).
  void forward_ratio(const cv::Mat& u, const cv::Mat& wdata, const RlPointwise& p,
                     cv::Mat& ratio);
  // to = rl_update(from, H^T ratio, scale) (scale may be null).
  void backward_update(const cv::Mat& ratio, const cv::Mat& from, const float* scale,
                       bool non_negative, cv::Mat& to);

 private:
  // y (h x w) = the image extended at the model's boundary (halo ly/cy rows, lx/cx columns),
  // correlated with `ctaps` down and `rtaps` across; epilogue(i0, rows) runs on each finished
  // band of y's rows. H is (acol_, arow_); for the zero boundary H^T is (col_, row_).
  template <class Epilogue>
  void correlate_extended(const cv::Mat& u, const cv::Mat& ctaps, const cv::Mat& rtaps,
                          cv::Mat& y, Epilogue&& epilogue);
  // H^T r for the symmetric and periodic boundaries: the full correlation, folded back.
  void backward_folded(const cv::Mat& r, cv::Mat& back);

  int h_, w_, kh_, kw_, cy_, cx_, ly_, lx_, hext_, wext_;
  RlBoundary boundary_;
  int border_;
  RowExtension row_ext_;             // a row's halo (lx_ before, cx_ after)
  cv::Mat col_, row_, acol_, arow_;  // as is (backward) and reversed (forward)
  cv::Mat tmp_;                      // hext x w: the row pass of the extended image
  cv::Mat rpad_, tpad_, full_, scratch_;  // backward_folded only
};

}  // namespace erfinv_stage
