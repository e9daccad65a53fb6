#include "rl_boundary.hpp"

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

void RowExtension::fill_halo(float* ext, int lanes) const {
  const std::size_t L = lanes;
  if (zero_) {
    std::fill(ext, ext + left_ * L, 0.f);
    std::fill(ext + (left_ + n_) * L, ext + size() * L, 0.f);
    return;
  }
  const float* row = ext + left_ * L;
  for (int t = 0; t < left_; ++t) std::copy_n(row + left_src_[t] * L, L, ext + t * L);
  for (int t = 0; t < right_; ++t)
    std::copy_n(row + right_src_[t] * L, L, ext + (left_ + n_ + t) * L);
}

void RowExtension::fold(const float* ext, float* out, int lanes) const {
  const std::size_t L = lanes;
  std::copy(ext + left_ * L, ext + (left_ + n_) * L, out);
  if (zero_) return;
  auto add = [&](const float* from, int to) {
    for (std::size_t l = 0; l < L; ++l) out[to * L + l] += from[l];
  };
  for (int t = 0; t < left_; ++t) add(ext + t * L, left_src_[t]);
  for (int t = 0; t < right_; ++t) add(ext + (left_ + n_ + t) * L, right_src_[t]);
}

void fold_2d(const cv::Mat& full, int top, int left, int h, int w, int border, cv::Mat& out,
             cv::Mat& scratch) {
  const int hext = full.rows, wext = full.cols;
  scratch.create(hext, w, CV_32F);
  for (int t = 0; t < hext; ++t) {
    const float* src = full.ptr<float>(t);
    float* dst = scratch.ptr<float>(t);
    std::copy(src + left, src + left + w, dst);
    for (int s = 0; s < left; ++s) dst[cv::borderInterpolate(s - left, w, border)] += src[s];
    for (int s = left + w; s < wext; ++s) dst[cv::borderInterpolate(s - left, w, border)] += src[s];
  }
  out.create(h, w, CV_32F);
  scratch(cv::Rect(0, top, w, h)).copyTo(out);
  for (int t = 0; t < hext; ++t) {
    if (t >= top && t < top + h) continue;
    cv::Mat dst = out.row(cv::borderInterpolate(t - top, h, border));
    dst += scratch.row(t);
  }
}

}  // namespace erfinv_stage
