// AffineResampler: the tracking camera's fixed bilinear map. Its separable path (no rotation)
// gives cv::warpAffine's image to within warpAffine's own 1/32 px weight grid, to float rounding at
// whole and half pixels, with the edges replicated; a rotated map gives warpAffine's bits; bad input
// is refused naming it.
#include "erfinv_stage/imaging/affine_resampler.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {
namespace {

cv::Mat random_image(cv::Size s, int seed) {
  cv::Mat m(s, CV_32FC1);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0.0, 1.0);
  return m;
}

cv::Mat opencv_warp(const cv::Mat& src, const cv::Matx23d& map, cv::Size out) {
  cv::Mat dst;
  cv::warpAffine(src, dst, cv::Mat(map), out, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  return dst;
}

// The bilinear value at (sx, sy), edges replicated, in double.
double bilinear(const cv::Mat& src, double sx, double sy) {
  const auto at = [&](int c, int r) {
    return static_cast<double>(src.at<float>(std::clamp(r, 0, src.rows - 1), std::clamp(c, 0, src.cols - 1)));
  };
  const int x0 = static_cast<int>(std::floor(sx)), y0 = static_cast<int>(std::floor(sy));
  const double fx = sx - x0, fy = sy - y0;
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) + fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

TEST(AffineResampler, AnUpsamplingMapIsSeparableAndIsTheBilinearImage) {
  const cv::Mat src = random_image({170, 130}, 1);
  // The default tracking camera's kind of map: 0.5 footprint px per tracking px, shifted.
  const cv::Matx23d map(0.5, 0, 3.37, 0, 0.5, 2.81);
  const AffineResampler r(map, src.size(), {300, 220});
  ASSERT_TRUE(r.separable());
  cv::Mat out;
  r.apply(src, out);
  ASSERT_EQ(out.size(), cv::Size(300, 220));
  double worst = 0;
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x)
      worst = std::max(worst, std::abs(out.at<float>(y, x) - bilinear(src, 0.5 * x + 3.37, 0.5 * y + 2.81)));
  EXPECT_LT(worst, 1e-5);
  // warpAffine rounds its weights to 1/32: at most 1/64 of a step of at most 1, per axis.
  EXPECT_LE(cv::norm(out, opencv_warp(src, map, out.size()), cv::NORM_INF), 2.0 / 64 + 1e-6);
}

TEST(AffineResampler, HalfPixelsAndEdgesAreExactlyWarpAffines) {
  const cv::Mat src = random_image({64, 48}, 2);
  // Whole and half pixels (weights 0 and 1/2, on warpAffine's grid too), running off every edge.
  const cv::Matx23d map(0.5, 0, -5.0, 0, 1.5, -4.5);
  const AffineResampler r(map, src.size(), {160, 48});
  cv::Mat out;
  r.apply(src, out);
  EXPECT_LE(cv::norm(out, opencv_warp(src, map, out.size()), cv::NORM_INF), 1e-6);  // float rounding
}

TEST(AffineResampler, ARotatedMapGivesWarpAffinesBitsInItsStrips) {
  const cv::Mat src = random_image({300, 260}, 3);
  const double c = std::cos(0.3), s = std::sin(0.3);
  const cv::Matx23d map(0.8 * c, -0.8 * s, 60.2, 0.8 * s, 0.8 * c, 10.7);
  const AffineResampler r(map, src.size(), {320, 250});  // 80,000 px: two strips
  ASSERT_FALSE(r.separable());
  cv::Mat out;
  r.apply(src, out);
  EXPECT_EQ(cv::norm(out, opencv_warp(src, map, out.size()), cv::NORM_INF), 0.0);
}

TEST(AffineResampler, ItsOutputBufferIsReusedAndMayBeTheInputs) {
  const cv::Mat src = random_image({40, 30}, 4);
  const AffineResampler r(cv::Matx23d(1, 0, 0.25, 0, 1, 0.75), src.size(), src.size());
  cv::Mat out;
  r.apply(src, out);
  const uchar* buffer = out.data;
  r.apply(src, out);
  EXPECT_EQ(out.data, buffer);
  cv::Mat in_place = src.clone();
  r.apply(in_place, in_place);
  EXPECT_EQ(cv::norm(in_place, out, cv::NORM_INF), 0.0);
}

TEST(AffineResampler, BadInputIsRefusedNamingIt) {
  EXPECT_THROW(AffineResampler(cv::Matx23d(1, 0, NAN, 0, 1, 0), {4, 4}, {4, 4}), InvalidArgument);
  EXPECT_THROW(AffineResampler(cv::Matx23d(1, 0, 0, 0, 1, 0), {0, 4}, {4, 4}), InvalidArgument);
  const AffineResampler r(cv::Matx23d(1, 0, 0, 0, 1, 0), {4, 4}, {4, 4});
  cv::Mat out;
  try {
    r.apply(cv::Mat(5, 4, CV_32FC1, cv::Scalar(0)), out);
    FAIL() << "a 4x5 input was taken";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("4x4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(r.apply(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), out), InvalidArgument);
}

}  // namespace
}  // namespace erfinv_stage
