#include "erfinv_stage/imaging/affine_resampler.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {
namespace {

// cv::warpAffine's stripes are dst.total() / 2^16: up to 2^16 pixels is one, on the calling thread.
constexpr int kWarpStripePixels = 1 << 16;

void require_size(const std::string& name, cv::Size s) {
  if (s.width <= 0 || s.height <= 0)
    throw InvalidArgument(name, std::to_string(s.width) + "x" + std::to_string(s.height), "must not be empty");
}

}  // namespace

std::vector<AffineResampler::Tap> AffineResampler::taps(double scale, double offset, int count, int limit) {
  std::vector<Tap> out(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    const double s = scale * k + offset, f = std::floor(s);
    Tap& t = out[static_cast<std::size_t>(k)];
    // Replicated edges: both taps clamped into the input (the weight then blends equal values).
    const double lo = 0, hi = limit - 1;
    t.i0 = static_cast<int>(std::clamp(f, lo, hi));
    t.i1 = static_cast<int>(std::clamp(f + 1, lo, hi));
    t.w = static_cast<float>(s - f);
  }
  return out;
}

AffineResampler::AffineResampler(const cv::Matx23d& map, cv::Size in, cv::Size out)
    : map_(map), in_(in), out_(out) {
  for (int i = 0; i < 6; ++i) require_finite("affine map element " + std::to_string(i), map.val[i]);
  require_size("resampler input size", in);
  require_size("resampler output size", out);
  separable_ = map(0, 1) == 0.0 && map(1, 0) == 0.0;
  if (!separable_) return;
  rows_ = taps(map(1, 1), map(1, 2), out.height, in.height);
  cols_ = taps(map(0, 0), map(0, 2), out.width, in.width);
  col_lo_ = in.width - 1, col_hi_ = 0;
  for (const Tap& c : cols_) col_lo_ = std::min(col_lo_, c.i0), col_hi_ = std::max(col_hi_, c.i1);
}

void AffineResampler::apply(const cv::Mat& src, cv::Mat& dst) const {
  if (src.type() != CV_32FC1)
    throw InvalidArgument("resampler input type", src.type(), "must be CV_32FC1 (" + std::to_string(CV_32FC1) + ")");
  if (src.size() != in_)
    throw InvalidArgument("resampler input size", std::to_string(src.cols) + "x" + std::to_string(src.rows),
                          "must be " + std::to_string(in_.width) + "x" + std::to_string(in_.height));
  if (dst.data == src.data) {  // never written while read
    apply(src.clone(), dst);
    return;
  }
  dst.create(out_, CV_32FC1);
  if (!separable_) {
    const int rows_per_strip = std::max(1, kWarpStripePixels / out_.width);
    for (int r0 = 0; r0 < out_.height; r0 += rows_per_strip) {
      const cv::Matx23d m(map_(0, 0), map_(0, 1), map_(0, 2) + map_(0, 1) * r0,
                          map_(1, 0), map_(1, 1), map_(1, 2) + map_(1, 1) * r0);
      cv::Mat strip = dst.rowRange(r0, std::min(out_.height, r0 + rows_per_strip));
      cv::warpAffine(src, strip, cv::Mat(m), strip.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                     cv::BORDER_REPLICATE);
    }
    return;
  }
  thread_local std::vector<float> blend;  // one output row's input row, blended vertically
  blend.resize(static_cast<std::size_t>(in_.width));
  for (int y = 0; y < out_.height; ++y) {
    const Tap& r = rows_[static_cast<std::size_t>(y)];
    const float* a = src.ptr<float>(r.i0);
    const float* b = src.ptr<float>(r.i1);
    const float w = r.w;
    float* v = blend.data();
    for (int i = col_lo_; i <= col_hi_; ++i) v[i] = a[i] + w * (b[i] - a[i]);
    float* o = dst.ptr<float>(y);
    for (int x = 0; x < out_.width; ++x) {
      const Tap& c = cols_[static_cast<std::size_t>(x)];
      o[x] = v[c.i0] + c.w * (v[c.i1] - v[c.i0]);
    }
  }
}

}  // namespace erfinv_stage
