#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "erfinv_stage/imaging/camera_model.hpp"
#include "erfinv_stage/core/errors.hpp"

using namespace erfinv_stage;

TEST(CameraModel, PxPerMmIsFocalLengthOverWorkingDistance) {
  EXPECT_DOUBLE_EQ(px_per_mm(2400, 300), 8.0);
  CameraModel cam;
  EXPECT_DOUBLE_EQ(cam.px_per_mm(), 8.0);  // lab default
  EXPECT_THROW(px_per_mm(0, 300), InvalidArgument);
  EXPECT_THROW(px_per_mm(2400, -1), InvalidArgument);
  EXPECT_THROW(px_per_mm(NAN, 300), InvalidArgument);
}

TEST(CameraModel, DefaultMotionDirectionIsMinusColumns) {
  CameraModel cam;
  EXPECT_EQ(cam.image_motion_direction(), cv::Point2d(-1, 0));
  cam.motion_angle_deg = 90;
  EXPECT_EQ(cam.image_motion_direction(), cv::Point2d(0, 1));
}

TEST(CameraModel, RoiDefaultsToTheSensorAndIsChecked) {
  CameraModel cam;
  EXPECT_EQ(cam.effective_roi(), cv::Rect(0, 0, 1936, 1216));
  cam.roi = cv::Rect(100, 50, 320, 240);
  EXPECT_NO_THROW(cam.validate());
  EXPECT_EQ(cam.effective_roi(), cam.roi);
  cam.roi = cv::Rect(1800, 0, 320, 240);  // past the right edge
  EXPECT_THROW(cam.validate(), InvalidArgument);
  cam.roi = cv::Rect(0, 0, 0, 10);
  EXPECT_THROW(cam.validate(), InvalidArgument);
  cam.roi = cv::Rect();
  cam.sensor_width = 0;
  EXPECT_THROW(cam.validate(), InvalidArgument);
}

TEST(CameraModel, BitDepthMustBe8_12_16) {
  EXPECT_EQ(max_digital_number(8), 255);
  EXPECT_EQ(max_digital_number(12), 4095);
  EXPECT_EQ(max_digital_number(16), 65535);
  EXPECT_THROW(max_digital_number(10), InvalidArgument);
  CameraModel cam;
  cam.bit_depth = 14;
  EXPECT_THROW(cam.validate(), InvalidArgument);
}

TEST(Quantize, SaturatesClipsAndRoundsToLevels) {
  cv::Mat img = (cv::Mat_<float>(1, 6) << -0.2f, 0.0f, 0.5f, 0.999f, 1.0f, 1.7f);
  cv::Mat q = quantize(img, 8);
  EXPECT_FLOAT_EQ(q.at<float>(0), 0.0f);
  EXPECT_FLOAT_EQ(q.at<float>(1), 0.0f);
  EXPECT_FLOAT_EQ(q.at<float>(2), 128.0f / 255.0f);  // 127.5 rounds to even
  EXPECT_FLOAT_EQ(q.at<float>(3), 1.0f);             // 254.745 -> 255
  EXPECT_FLOAT_EQ(q.at<float>(4), 1.0f);
  EXPECT_FLOAT_EQ(q.at<float>(5), 1.0f);             // saturated
  cv::Mat inf = (cv::Mat_<float>(1, 1) << INFINITY);
  EXPECT_FLOAT_EQ(quantize(inf, 12).at<float>(0), 1.0f);
}

TEST(Quantize, ErrorIsAtMostHalfAStepAndValuesAreOnTheGrid) {
  for (int bits : {8, 12, 16}) {
    const double levels = max_digital_number(bits);
    cv::Mat ramp(1, 10001, CV_32FC1);
    for (int i = 0; i < ramp.cols; ++i) ramp.at<float>(i) = static_cast<float>(i / 10000.0);
    cv::Mat q = quantize(ramp, bits);
    for (int i = 0; i < ramp.cols; ++i) {
      const double dn = q.at<float>(i) * levels;
      EXPECT_NEAR(dn, std::round(dn), 1e-2) << bits << " bits";  // float holds 24 bits
      EXPECT_LE(std::abs(q.at<float>(i) - ramp.at<float>(i)), 0.5 / levels + 1e-6) << bits;
    }
    // The number of distinct values is the number of levels the ramp crosses.
    std::set<float> distinct(q.begin<float>(), q.end<float>());
    EXPECT_EQ(distinct.size(), std::min<std::size_t>(levels + 1, ramp.cols)) << bits;
  }
}

// The vectorised rounding is std::nearbyint's (ties to even) bit for bit, ties included.
TEST(Quantize, RoundsAsNearbyint) {
  cv::Mat img(1, 100000, CV_32FC1);
  cv::randu(img, -0.1, 1.1);
  for (int i = 0; i < 4096; ++i) img.at<float>(i) = static_cast<float>((i + 0.5) / 4095.0);  // near ties
  for (int bits : {8, 12, 16}) {
    const double levels = max_digital_number(bits);
    const cv::Mat q = quantize(img, bits);
    for (int i = 0; i < img.cols; ++i) {
      const double v = std::min(std::max(img.at<float>(i), 0.0f), 1.0f);
      ASSERT_EQ(q.at<float>(i), static_cast<float>(std::nearbyint(v * levels) / levels)) << bits << " " << i;
    }
  }
}

TEST(Quantize, RejectsBadImages) {
  EXPECT_THROW(quantize(cv::Mat(), 8), InvalidArgument);
  EXPECT_THROW(quantize(cv::Mat(2, 2, CV_8UC1, cv::Scalar(1)), 8), InvalidArgument);
  cv::Mat nan = (cv::Mat_<float>(1, 2) << 0.5f, NAN);
  EXPECT_THROW(quantize(nan, 8), InvalidArgument);
  EXPECT_THROW(quantize(cv::Mat(2, 2, CV_32FC1, cv::Scalar(0.5)), 10), InvalidArgument);
}
