#include "rl_separable.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <vector>

#include "lane_correlation.hpp"
#include "row_correlation.hpp"

namespace erfinv_stage {
namespace {

// Per-thread scratch of the row passes, kept between calls: a fresh 128 KB buffer per call
// would be mmapped and faulted in anew each time.
std::vector<float>& scratch(int which, std::size_t size) {
  thread_local std::vector<float> buffers[2];
  buffers[which].resize(size);
  return buffers[which];
}

// y (rows x cols) = valid row correlation of x's rows (cols + k - 1 wide) with a, threaded over
// groups of kLanes rows, which are interleaved for the lane correlation and back.
void rows_pass(const cv::Mat& x, const cv::Mat& a, cv::Mat& y, int cols) {
  const int k = a.cols, groups = (y.rows + kLanes - 1) / kLanes;
  cv::parallel_for_(cv::Range(0, groups), [&](const cv::Range& range) {
    std::vector<float>& in = scratch(0, static_cast<std::size_t>(cols + k - 1) * kLanes);
    std::vector<float>& out = scratch(1, static_cast<std::size_t>(cols) * kLanes);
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

// y rows [top, top + u.rows) = valid row correlation of u's rows, each extended by `ext`
// (`left` halo pixels before), with a: the halo is made in the interleaved buffer, so the
// image is never copied into a bordered one.
void rows_pass_extended(const cv::Mat& u, const RowExtension& ext, int left, const cv::Mat& a,
                        cv::Mat& y, int top) {
  const int k = a.cols, w = u.cols, groups = (u.rows + kLanes - 1) / kLanes;
  cv::parallel_for_(cv::Range(0, groups), [&](const cv::Range& range) {
    std::vector<float>& in = scratch(0, static_cast<std::size_t>(ext.size()) * kLanes);
    std::vector<float>& out = scratch(1, static_cast<std::size_t>(w) * kLanes);
    for (int gi = range.start; gi < range.end; ++gi) {
      const int r0 = gi * kLanes, nr = std::min(kLanes, u.rows - r0);
      const float* src[kLanes];
      float* dst[kLanes];
      for (int r = 0; r < nr; ++r)
        src[r] = u.ptr<float>(r0 + r), dst[r] = y.ptr<float>(top + r0 + r);
      interleave_rows(src, nr, w, in.data() + static_cast<std::size_t>(left) * kLanes);
      ext.fill_halo(in.data(), kLanes);
      correlate_lanes(in.data(), kLanes, w, a.ptr<float>(), k, out.data(), kLanes);
      deinterleave_rows(out.data(), nr, w, dst);
    }
  });
}

// Bands of output rows for the column pass (threads take whole bands).
constexpr int kBand = 64;

// y (rows_out x cols) = valid column correlation of x with a, threaded over bands of output
// rows: strips of kLanes columns by the lane correlation, the last cols % kLanes tap by tap;
// then epilogue(i0, rows) on the band.
template <class Epilogue>
void columns_pass(const cv::Mat& x, const cv::Mat& a, cv::Mat& y, Epilogue&& epilogue) {
  const int k = static_cast<int>(a.total()), strips = y.cols / kLanes;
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
      epilogue(i0, rows);
    }
  });
}

void columns_pass(const cv::Mat& x, const cv::Mat& a, cv::Mat& y) {
  columns_pass(x, a, y, [](int, int) {});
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
      boundary_(boundary), border_(opencv_border(boundary)), row_ext_(w_, lx_, cx_, boundary) {
  col_ = col.reshape(1, 1).clone();
  row_ = row.reshape(1, 1).clone();
  cv::flip(col_, acol_, 1);
  cv::flip(row_, arow_, 1);
  // The halo rows stay 0 for the zero boundary; the others copy them from their sources.
  tmp_ = cv::Mat::zeros(hext_, w_, CV_32F);
}

template <class Epilogue>
void SeparableModel::correlate_extended(const cv::Mat& u, const cv::Mat& ctaps,
                                        const cv::Mat& rtaps, cv::Mat& y, Epilogue&& epilogue) {
  rows_pass_extended(u, row_ext_, lx_, rtaps, tmp_, ly_);
  if (boundary_ != RlBoundary::Zero) {
    // A halo row of the extended image is a copy of an image row: so is its row pass.
    for (int t = 0; t < hext_; ++t) {
      if (t >= ly_ && t < ly_ + h_) continue;
      tmp_.row(ly_ + cv::borderInterpolate(t - ly_, h_, border_)).copyTo(tmp_.row(t));
    }
  }
  y.create(h_, w_, CV_32F);
  CV_Assert(y.isContinuous());
  columns_pass(tmp_, ctaps, y, epilogue);
}

void SeparableModel::forward(const cv::Mat& u, cv::Mat& reblurred) {
  correlate_extended(u, acol_, arow_, reblurred, [](int, int) {});
}

void SeparableModel::forward_ratio(const cv::Mat& u, const cv::Mat& wdata, const RlPointwise& p,
                                   cv::Mat& ratio) {
  CV_Assert(wdata.isContinuous());
  correlate_extended(u, acol_, arow_, ratio, [&](int i0, int rows) {
    float* y = ratio.ptr<float>(i0);  // continuous: the band is one run of rows * w floats
    rl_ratio_vectorised(y, wdata.ptr<float>(i0), rows * w_, p, y);
  });
}

void SeparableModel::backward(const cv::Mat& r, cv::Mat& back) {
  if (boundary_ == RlBoundary::Zero)  // scikit-image's 'same' crop: the unreversed model
    correlate_extended(r, col_, row_, back, [](int, int) {});
  else
    backward_folded(r, back);
}

void SeparableModel::backward_update(const cv::Mat& ratio, const cv::Mat& from,
                                     const float* scale, bool non_negative, cv::Mat& to) {
  CV_Assert(from.isContinuous());
  auto update = [&](int i0, int rows) {
    float* y = to.ptr<float>(i0);
    rl_update_vectorised(from.ptr<float>(i0), y,
                         scale ? scale + static_cast<std::size_t>(i0) * w_ : nullptr, rows * w_,
                         non_negative, y);
  };
  if (boundary_ == RlBoundary::Zero) {
    correlate_extended(ratio, col_, row_, to, update);
    return;
  }
  backward_folded(ratio, to);
  update(0, h_);
}

void SeparableModel::backward_folded(const cv::Mat& r, cv::Mat& back) {
  // Full convolution with the reversed kernel = valid correlation of the zero-padded r with
  // the kernel as is.
  if (rpad_.empty()) {
    rpad_ = cv::Mat::zeros(h_, w_ + 2 * (kw_ - 1), CV_32F);
    tpad_ = cv::Mat::zeros(h_ + 2 * (kh_ - 1), wext_, CV_32F);
    full_.create(hext_, wext_, CV_32F);
  }
  r.copyTo(rpad_(cv::Rect(kw_ - 1, 0, w_, h_)));
  cv::Mat t = tpad_(cv::Rect(0, kh_ - 1, wext_, h_));
  rows_pass(rpad_, row_, t, wext_);
  columns_pass(tpad_, col_, full_);  // hext x wext
  fold_2d(full_, ly_, lx_, h_, w_, border_, back, scratch_);
}

}  // namespace erfinv_stage
