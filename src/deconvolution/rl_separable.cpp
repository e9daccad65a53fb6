#include "rl_separable.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <vector>

#include "lane_correlation.hpp"
#include "rl_boundary.hpp"
#include "row_correlation.hpp"

namespace erfinv_stage {
namespace {

// y (rows_out x cols) = valid row correlation of x with a, threaded over groups of kLanes
// rows, which are interleaved for the lane correlation and back.
void rows_pass(const cv::Mat& x, const cv::Mat& a, cv::Mat& y, int cols) {
  const int k = a.cols, groups = (y.rows + kLanes - 1) / kLanes;
  cv::parallel_for_(cv::Range(0, groups), [&](const cv::Range& range) {
    std::vector<float> in(static_cast<std::size_t>(cols + k - 1) * kLanes), out(cols * kLanes);
    for (int gi = range.start; gi < range.end; ++gi) {
      const int r0 = gi * kLanes, nr = std::min(kLanes, y.rows - r0);
      const float* src[kLanes];
      float* dst[kLanes];
      for (int r = 0; r < nr; ++r) src[r] = x.ptr<float>(r0 + r), dst[r] = y.ptr<float>(r0 + r);
      interleave_rows(src, nr, cols + k - 1, in.data());
      correlate_lanes(in.data(), kLanes, cols, a.ptr<float>(), k, out.data(), kLanes);
      deinterleave_rows(out.data(), nr, cols, dst);
    }
  });
}

// y (rows_out x cols) = valid column correlation of x with a, threaded over output rows: strips
// of kLanes columns by the lane correlation, the last cols % kLanes tap by tap.
void columns_pass(const cv::Mat& x, const cv::Mat& a, cv::Mat& y) {
  const int k = static_cast<int>(a.total()), strips = y.cols / kLanes;
  // Bands of 64 output rows (threads take whole bands): the band's k + 63 input rows stay in L2 while every strip uses them.
  constexpr int kBand = 64;
  const int bands = (y.rows + kBand - 1) / kBand;
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& r) {
    for (int b = r.start; b < r.end; ++b) {
      const int i0 = b * kBand, rows = std::min(kBand, y.rows - i0);
      for (int j = 0; j < strips * kLanes; j += kLanes)
        correlate_lanes(x.ptr<float>(i0) + j, x.step1(), rows, a.ptr<float>(), k,
                        y.ptr<float>(i0) + j, y.step1());
      if (strips * kLanes < y.cols)
        correlate_columns(x.ptr<float>(i0) + strips * kLanes, x.step1(), rows,
                          y.cols - strips * kLanes, a.ptr<float>(), k,
                          y.ptr<float>(i0) + strips * kLanes, y.step1());
    }
  });
}

}  // namespace

bool separate_kernel(const cv::Mat& kernel, cv::Mat& col, cv::Mat& row) {
  if (kernel.rows < 2 || kernel.cols < 2) return false;
  cv::Mat k64, w, u, vt;
  kernel.convertTo(k64, CV_64F);
  cv::SVD::compute(k64, w, u, vt);
  const double s = std::sqrt(w.at<double>(0));
  cv::Mat c = u.col(0) * s, r = vt.row(0) * s;
  if (cv::sum(c)[0] < 0) {
    c = -c;
    r = -r;
  }
  double peak = 0, err = 0, cmin = 0, rmin = 0;
  cv::minMaxLoc(k64, nullptr, &peak);
  err = cv::norm(k64 - c * r, cv::NORM_INF);
  cv::minMaxLoc(c, &cmin);
  cv::minMaxLoc(r, &rmin);
  if (!(err <= 1e-6 * peak) || cmin < -1e-9 * peak || rmin < -1e-9 * peak) return false;
  c = cv::max(c, 0.0);
  r = cv::max(r, 0.0);
  c.convertTo(col, CV_32F);
  r.convertTo(row, CV_32F);
  return true;
}

SeparableModel::SeparableModel(cv::Size image, const cv::Mat& col, const cv::Mat& row,
                               RlBoundary boundary)
    : h_(image.height), w_(image.width), kh_(static_cast<int>(col.total())),
      kw_(static_cast<int>(row.total())), cy_((kh_ - 1) / 2), cx_((kw_ - 1) / 2),
      ly_(kh_ - 1 - cy_), lx_(kw_ - 1 - cx_), hext_(h_ + kh_ - 1), wext_(w_ + kw_ - 1),
      boundary_(boundary), border_(opencv_border(boundary)) {
  col_ = col.reshape(1, 1).clone();
  row_ = row.reshape(1, 1).clone();
  cv::flip(col_, acol_, 1);
  cv::flip(row_, arow_, 1);
  tmp_.create(hext_, w_, CV_32F);
  rpad_ = cv::Mat::zeros(h_, w_ + 2 * (kw_ - 1), CV_32F);
  tpad_ = cv::Mat::zeros(h_ + 2 * (kh_ - 1), wext_, CV_32F);
  full_.create(hext_, wext_, CV_32F);
}

void SeparableModel::forward(const cv::Mat& u, cv::Mat& reblurred) {
  cv::copyMakeBorder(u, ext_, ly_, cy_, lx_, cx_, border_, cv::Scalar(0));
  rows_pass(ext_, arow_, tmp_, w_);  // hext x w
  reblurred.create(h_, w_, CV_32F);
  columns_pass(tmp_, acol_, reblurred);
}

void SeparableModel::backward(const cv::Mat& r, cv::Mat& back) {
  // Full convolution with the reversed kernel = valid correlation of the zero-padded r with
  // the kernel as is.
  r.copyTo(rpad_(cv::Rect(kw_ - 1, 0, w_, h_)));
  cv::Mat t = tpad_(cv::Rect(0, kh_ - 1, wext_, h_));
  rows_pass(rpad_, row_, t, wext_);
  columns_pass(tpad_, col_, full_);  // hext x wext
  if (boundary_ == RlBoundary::Zero) {  // scikit-image's 'same' crop (offset c)
    full_(cv::Rect(cx_, cy_, w_, h_)).copyTo(back);
    return;
  }
  fold_2d(full_, ly_, lx_, h_, w_, border_, back, scratch_);
}

}  // namespace erfinv_stage
