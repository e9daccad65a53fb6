#include "axis_aligned_bilinear.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace erfinv_stage {

void axis_aligned_bilinear(const cv::Mat& src, const cv::Matx23d& m, cv::Size size, cv::Mat& out) {
  // Source coordinate s -> its two taps (replicated past the border) and the second's weight.
  const auto taps = [](double s, int n, int* i0, int* i1) {
    const double c = std::clamp(s, -1.0, double(n)), f = std::floor(c);
    *i0 = std::clamp(static_cast<int>(f), 0, n - 1);
    *i1 = std::clamp(static_cast<int>(f) + 1, 0, n - 1);
    return static_cast<float>(c - f);
  };
  std::vector<int> x0(size.width), x1(size.width);
  std::vector<float> wx(size.width);
  for (int x = 0; x < size.width; ++x) wx[x] = taps(m(0, 0) * x + m(0, 2), src.cols, &x0[x], &x1[x]);
  out.create(size, CV_32FC1);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      int y0, y1;
      const float wy = taps(m(1, 1) * y + m(1, 2), src.rows, &y0, &y1);
      const float *a = src.ptr<float>(y0), *b = src.ptr<float>(y1);
      float* o = out.ptr<float>(y);
      for (int x = 0; x < size.width; ++x) {
        const float top = a[x0[x]] + wx[x] * (a[x1[x]] - a[x0[x]]);
        const float bottom = b[x0[x]] + wx[x] * (b[x1[x]] - b[x0[x]]);
        o[x] = top + wy * (bottom - top);
      }
    }
  });
}

}  // namespace erfinv_stage
