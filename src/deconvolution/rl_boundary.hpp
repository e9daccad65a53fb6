// Boundary extension for the 1-D (row) engine and its adjoint, the fold. A row of n pixels is
// extended by `left` pixels before and `right` after; the fold adds each halo value back onto
// the pixel it was copied from, so fold = extension^T exactly.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "erfinv_stage/deconvolution/rl_options.hpp"

namespace erfinv_stage {

// cv::BORDER_CONSTANT (zero), BORDER_REFLECT (symmetric, edge pixel repeated) or BORDER_WRAP
// (periodic; also for Taper).
int opencv_border(RlBoundary boundary);

class RowExtension {
 public:
  RowExtension(int n, int left, int right, RlBoundary boundary);
  int size() const { return n_ + left_ + right_; }
  // ext[0 .. size()) from row[0 .. n)
  void extend(const float* row, float* ext) const;
  // out[0 .. n) = interior of ext + every halo value added at its source pixel.
  void fold(const float* ext, float* out) const { fold(ext, out, 1); }
  // The same on rows of `lanes` floats per pixel (interleaved rows, lane_correlation.hpp):
  // fill_halo sets ext's halos from its own interior; fold as above.
  void fill_halo(float* ext, int lanes) const;
  void fold(const float* ext, float* out, int lanes) const;

 private:
  int n_, left_, right_;
  bool zero_;
  std::vector<int> left_src_, right_src_;  // source pixel of each halo pixel
};

// 2-D fold: `full` is an image extended by (top, left) before and the rest after by
// copyMakeBorder with `border`; out (h x w) = its interior + every halo value added at its
// source pixel (the adjoint of copyMakeBorder). `scratch` is reused between calls.
void fold_2d(const cv::Mat& full, int top, int left, int h, int w, int border, cv::Mat& out,
             cv::Mat& scratch);

}  // namespace erfinv_stage
