// A PSF laid on its motion axis: the row itself at 0 deg, mirrored at 180 deg, the column at
// 90 deg, split between neighbouring bins at 45 deg (sum kept); no centre pixel is refused.
#include <gtest/gtest.h>

#include <numeric>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/monitor/psf_profile.hpp"

using namespace erfinv_stage;

namespace {

Psf psf_of(cv::Mat k, double angle) {
  Psf p;
  p.kernel = k;
  p.px_per_mm = 10;
  p.angle_deg = angle;
  return p;
}

double sum(const Curve& c) { return std::accumulate(c.y.begin(), c.y.end(), 0.0); }

}  // namespace

TEST(PsfAxisProfile, RowAtZeroDegreesIsItself) {
  const cv::Mat k = (cv::Mat_<float>(1, 5) << 0.1f, 0.2f, 0.4f, 0.2f, 0.1f);
  const Curve c = psf_axis_profile(psf_of(k, 0));
  ASSERT_EQ(c.x.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_DOUBLE_EQ(c.x[i], i - 2);
    EXPECT_NEAR(c.y[i], k.at<float>(0, i), 1e-7);
  }
}

TEST(PsfAxisProfile, HalfTurnMirrorsAndQuarterTurnReadsTheColumn) {
  const cv::Mat row = (cv::Mat_<float>(1, 3) << 0.7f, 0.2f, 0.1f);
  const Curve mirrored = psf_axis_profile(psf_of(row, 180));
  ASSERT_EQ(mirrored.x.size(), 3u);
  EXPECT_NEAR(mirrored.y[0], 0.1, 1e-7);  // offset -1: the tap at column +1
  EXPECT_NEAR(mirrored.y[2], 0.7, 1e-7);
  const cv::Mat column = row.t();
  const Curve down = psf_axis_profile(psf_of(column, 90));
  ASSERT_EQ(down.x.size(), 3u);
  EXPECT_NEAR(down.y[0], 0.7, 1e-7);  // offset -1: row 0
  EXPECT_NEAR(down.y[2], 0.1, 1e-7);
}

TEST(PsfAxisProfile, DiagonalSplitsTapsAndKeepsTheSum) {
  cv::Mat k = cv::Mat::zeros(3, 3, CV_32F);
  k.at<float>(0, 0) = 0.25f;
  k.at<float>(1, 1) = 0.5f;
  k.at<float>(2, 2) = 0.25f;
  const Curve c = psf_axis_profile(psf_of(k, 45));
  // The corner taps lie at -+sqrt(2) px: split between bins -2, -1 and 1, 2.
  ASSERT_EQ(c.x.front(), -2);
  ASSERT_EQ(c.x.back(), 2);
  EXPECT_NEAR(sum(c), 1.0, 1e-9);
  EXPECT_NEAR(c.y[2], 0.5, 1e-9);
  const double f = std::sqrt(2.0) - 1;
  EXPECT_NEAR(c.y[0], 0.25 * f, 1e-7);
  EXPECT_NEAR(c.y[1], 0.25 * (1 - f), 1e-7);
}

TEST(PsfAxisProfile, NoCentrePixelIsRefused) {
  EXPECT_THROW(psf_axis_profile(psf_of(cv::Mat::ones(1, 4, CV_32F) / 4, 0)), InvalidArgument);
  EXPECT_THROW(psf_axis_profile(psf_of(cv::Mat(), 0)), InvalidArgument);
  EXPECT_THROW(psf_axis_profile(psf_of(cv::Mat::ones(1, 3, CV_32F) / 3, NAN)), InvalidArgument);
}
