#include "edge_taper.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <vector>

namespace erfinv_stage {
namespace {

// 1 - beta along one axis of n pixels, from the PSF projection p on that axis.
std::vector<double> taper_weights(const std::vector<double>& p, int n) {
  std::vector<double> alpha(n, 1.0);
  if (p.size() <= 1 || n < 3) return alpha;
  const int len = n - 1;
  std::vector<double> q(len, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) q[i % len] += p[i];
  std::vector<double> z(len, 0.0);
  for (int d = 0; d < len; ++d)
    for (int i = 0; i < len; ++i) z[d] += q[i] * q[(i + d) % len];
  const double zmax = *std::max_element(z.begin(), z.end());
  for (int i = 0; i < len; ++i) alpha[i] = 1.0 - z[i] / zmax;
  alpha[n - 1] = 1.0 - z[0] / zmax;
  return alpha;
}

}  // namespace

cv::Mat edge_taper(const cv::Mat& image, const cv::Mat& kernel) {
  CV_Assert(image.type() == CV_32FC1 && kernel.type() == CV_32FC1);
  const int kh = kernel.rows, kw = kernel.cols;
  const int cy = (kh - 1) / 2, cx = (kw - 1) / 2;
  std::vector<double> prow(kh, 0.0), pcol(kw, 0.0);
  for (int r = 0; r < kh; ++r)
    for (int c = 0; c < kw; ++c) {
      prow[r] += kernel.at<float>(r, c);
      pcol[c] += kernel.at<float>(r, c);
    }
  const std::vector<double> ar = taper_weights(prow, image.rows);
  const std::vector<double> ac = taper_weights(pcol, image.cols);

  // Circular blur: wrap-extend, then valid correlation with the reversed kernel.
  cv::Mat ext, a, corr;
  cv::copyMakeBorder(image, ext, kh - 1 - cy, cy, kw - 1 - cx, cx, cv::BORDER_WRAP);
  cv::flip(kernel, a, -1);
  cv::filter2D(ext, corr, CV_32F, a, cv::Point(0, 0), 0, cv::BORDER_CONSTANT);
  const cv::Mat blurred = corr(cv::Rect(0, 0, image.cols, image.rows));

  double lo = 0, hi = 0;
  cv::minMaxLoc(image, &lo, &hi);
  cv::Mat out(image.size(), CV_32F);
  for (int r = 0; r < image.rows; ++r) {
    const float* i = image.ptr<float>(r);
    const float* b = blurred.ptr<float>(r);
    float* o = out.ptr<float>(r);
    for (int c = 0; c < image.cols; ++c) {
      const double al = ar[r] * ac[c];
      o[c] = static_cast<float>(std::clamp(al * i[c] + (1 - al) * b[c], lo, hi));
    }
  }
  return out;
}

}  // namespace erfinv_stage
