// One fixed affine map, applied to many images of one size: the tracking camera's resampling of
// its footprint (TrackingRenderer), frame after frame. Bilinear, the output's pixel (x, y) read
// at input point M (x, y, 1) (cv::warpAffine's WARP_INVERSE_MAP), edges replicated.
//
// Always on the calling thread: cv::warpAffine hands an output of n pixels to its pool (TBB) as
// n / 2^16 stripes, whose threads run at normal priority, so the mock camera's real-time stream
// worker would wait for them whenever the other core is busy.
//  - Axis-aligned maps (no rotation; the default tracking camera) are separable: the two input
//    rows of an output row are blended, then the two columns of each output pixel, with the
//    exact sub-pixel weights. Tables of the rows' and columns' indices and weights are made once.
//    bench/erfinv_bench_render times it against cv::warpAffine.
//  - Other maps: cv::warpAffine in strips of at most 2^16 pixels, each one stripe, with the
//    strip's map (b + A (0, r0) for strip rows from r0), bit for bit the whole map's output.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace erfinv_stage {

class AffineResampler {
 public:
  // map: output pixel -> input point; in: the input images' size; out: the output's. Throws
  // InvalidArgument on a non-finite map or an empty size.
  AffineResampler(const cv::Matx23d& map, cv::Size in, cv::Size out);

  bool separable() const { return separable_; }
  // `src` (CV_32FC1, of the input size) into `dst` (CV_32FC1, of the output size; its buffer is
  // reused when it has that size). Throws InvalidArgument on a source of another size or type.
  void apply(const cv::Mat& src, cv::Mat& dst) const;

 private:
  // One output row's (or column's) two input rows (columns) and the weight of the second.
  struct Tap {
    int i0 = 0, i1 = 0;
    float w = 0;
  };
  static std::vector<Tap> taps(double scale, double offset, int count, int limit);

  cv::Matx23d map_;
  cv::Size in_, out_;
  bool separable_ = false;
  std::vector<Tap> rows_, cols_;
  int col_lo_ = 0, col_hi_ = 0;  // the input columns the output reads, [lo, hi]
};

}  // namespace erfinv_stage
