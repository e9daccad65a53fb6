// The 2-D engine's path for a separable (rank-1) PSF, K = col * row^T (a Gaussian, a box):
// the forward model and its adjoint as a row pass and a column pass of direct, vectorised
// correlation, threaded over rows. Same interface and boundary handling as the DFT model.
#pragma once

#include <opencv2/core.hpp>

#include "erfinv_stage/deconvolution/rl_options.hpp"

namespace erfinv_stage {

// True when kernel (CV_32FC1) equals col * row (col: kh x 1, row: 1 x kw, both >= 0) to
// 1e-6 of its peak; fills col and row.
bool separate_kernel(const cv::Mat& kernel, cv::Mat& col, cv::Mat& row);

class SeparableModel {
 public:
  SeparableModel(cv::Size image, const cv::Mat& col, const cv::Mat& row, RlBoundary boundary);
  void forward(const cv::Mat& u, cv::Mat& reblurred);  // H u
  void backward(const cv::Mat& r, cv::Mat& back);      // H^T r

 private:
  int h_, w_, kh_, kw_, cy_, cx_, ly_, lx_, hext_, wext_;
  RlBoundary boundary_;
  int border_;
  cv::Mat col_, row_, acol_, arow_;  // as is (backward) and reversed (forward)
  cv::Mat ext_, tmp_, rpad_, tpad_, full_, scratch_;
};

}  // namespace erfinv_stage
