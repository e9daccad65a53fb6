#include "erfinv_stage/rl_boundary.hpp"

#include <algorithm>

namespace erfinv_stage {

int opencv_border(RlBoundary boundary) {
  switch (boundary) {
    case RlBoundary::Zero: return cv::BORDER_CONSTANT;
    case RlBoundary::Symmetric: return cv::BORDER_REFLECT;
    case RlBoundary::Periodic:
    case RlBoundary::Taper: return cv::BORDER_WRAP;
  }
  return cv::BORDER_CONSTANT;
}

RowExtension::RowExtension(int n, int left, int right, RlBoundary boundary)
    : n_(n), left_(left), right_(right), zero_(boundary == RlBoundary::Zero) {
  if (zero_) return;
  const int border = opencv_border(boundary);
  for (int t = 0; t < left; ++t) left_src_.push_back(cv::borderInterpolate(t - left, n, border));
  for (int t = 0; t < right; ++t) right_src_.push_back(cv::borderInterpolate(n + t, n, border));
}

void RowExtension::extend(const float* row, float* ext) const {
  std::copy(row, row + n_, ext + left_);
  if (zero_) {
    std::fill(ext, ext + left_, 0.f);
    std::fill(ext + left_ + n_, ext + size(), 0.f);
    return;
  }
  for (int t = 0; t < left_; ++t) ext[t] = row[left_src_[t]];
  for (int t = 0; t < right_; ++t) ext[left_ + n_ + t] = row[right_src_[t]];
}

void RowExtension::fold(const float* ext, float* out) const {
  std::copy(ext + left_, ext + left_ + n_, out);
  if (zero_) return;
  for (int t = 0; t < left_; ++t) out[left_src_[t]] += ext[t];
  for (int t = 0; t < right_; ++t) out[right_src_[t]] += ext[left_ + n_ + t];
}

}  // namespace erfinv_stage
