// image_to_float / float_to_image: the one mapping of an encoding's digital numbers to the core's
// [0, 1] (8-bit / 255, 16-bit / 65535, float as is), round trips, colour to grey, and refusals
// (unknown or signed encodings, a message whose data is shorter than it says).
#include "erfinv_stage/ros/image_conversions.hpp"
#include "erfinv_stage/ros/camera_params.hpp"

#include <cv_bridge/cv_bridge.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <sensor_msgs/image_encodings.h>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {
namespace {

namespace enc = sensor_msgs::image_encodings;

sensor_msgs::Image msg(const cv::Mat& image, const std::string& encoding) {
  std_msgs::Header h;
  h.frame_id = "camera";
  return *cv_bridge::CvImage(h, encoding, image).toImageMsg();
}

TEST(ImageConversions, DigitalNumbersToUnitRange) {
  cv::Mat u8 = (cv::Mat_<uint8_t>(1, 3) << 0, 51, 255);
  cv::Mat f = image_to_float(msg(u8, enc::MONO8));
  ASSERT_EQ(f.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(f.at<float>(0, 1), 0.2f);
  EXPECT_FLOAT_EQ(f.at<float>(0, 2), 1.0f);
  cv::Mat u16 = (cv::Mat_<uint16_t>(1, 2) << 0, 65535);
  f = image_to_float(msg(u16, enc::MONO16));
  EXPECT_FLOAT_EQ(f.at<float>(0, 1), 1.0f);
  cv::Mat f32 = (cv::Mat_<float>(1, 2) << -0.5f, 1.5f);  // float: as it is, not clipped
  f = image_to_float(msg(f32, enc::TYPE_32FC1));
  EXPECT_FLOAT_EQ(f.at<float>(0, 0), -0.5f);
  EXPECT_FLOAT_EQ(f.at<float>(0, 1), 1.5f);
  cv::Mat f64 = (cv::Mat_<double>(1, 1) << 0.25);
  EXPECT_FLOAT_EQ(image_to_float(msg(f64, enc::TYPE_64FC1)).at<float>(0, 0), 0.25f);
}

TEST(ImageConversions, ChannelsKeptOrMadeGrey) {
  cv::Mat rgb(2, 2, CV_8UC3, cv::Scalar(255, 0, 0));  // red in rgb8, blue in bgr8
  const cv::Mat kept = image_to_float(msg(rgb, enc::RGB8));
  EXPECT_EQ(kept.type(), CV_32FC3);
  const float grey_red = image_to_float_mono(msg(rgb, enc::RGB8)).at<float>(0, 0);
  const float grey_blue = image_to_float_mono(msg(rgb, enc::BGR8)).at<float>(0, 0);
  EXPECT_NEAR(grey_red, 0.299f, 1e-3);   // ITU-R 601 weights: the channel order is honoured
  EXPECT_NEAR(grey_blue, 0.114f, 1e-3);
  cv::Mat two(2, 2, CV_8UC2, cv::Scalar(1, 2));
  EXPECT_THROW(image_to_float_mono(msg(two, "8UC2")), InvalidArgument);
}

TEST(ImageConversions, RoundTripsThroughEachEncoding) {
  cv::Mat f(3, 4, CV_32F);
  cv::randu(f, 0.0, 1.0);
  std_msgs::Header h;
  h.stamp = ros::Time(12, 5);
  for (const std::string& e : {enc::MONO8, enc::MONO16, enc::TYPE_32FC1, enc::TYPE_64FC1}) {
    const sensor_msgs::ImagePtr m = float_to_image(f, h, e);
    EXPECT_EQ(m->encoding, e);
    EXPECT_EQ(m->header.stamp, h.stamp);
    const double step = e == enc::MONO8 ? 1 / 255.0 : e == enc::MONO16 ? 1 / 65535.0 : 1e-7;
    EXPECT_LE(cv::norm(image_to_float(*m), f, cv::NORM_INF), step / 2 + 1e-7) << e;
  }
  // Integer encodings saturate at their range.
  cv::Mat over = (cv::Mat_<float>(1, 2) << -0.2f, 1.3f);
  const cv::Mat back = cv_bridge::toCvCopy(float_to_image(over, h, enc::MONO16))->image;
  EXPECT_EQ(back.at<uint16_t>(0, 0), 0);
  EXPECT_EQ(back.at<uint16_t>(0, 1), 65535);
  EXPECT_EQ(float_encoding(1), enc::TYPE_32FC1);
  EXPECT_EQ(float_encoding(3), enc::TYPE_32FC3);
}

TEST(ImageConversions, BadMessagesAreRefused) {
  cv::Mat s16(2, 2, CV_16SC1, cv::Scalar(3));
  EXPECT_THROW(image_to_float(msg(s16, enc::TYPE_16SC1)), InvalidArgument);
  sensor_msgs::Image m = msg(cv::Mat(2, 3, CV_8UC1, cv::Scalar(7)), enc::MONO8);
  m.encoding = "no-such-encoding";
  EXPECT_THROW(image_to_float(m), InvalidArgument);
  m = msg(cv::Mat(2, 3, CV_8UC1, cv::Scalar(7)), enc::MONO8);
  m.data.resize(4);  // shorter than step x height
  EXPECT_THROW(image_to_float(m), InvalidArgument);
  m = msg(cv::Mat(2, 3, CV_16UC1, cv::Scalar(7)), enc::MONO16);
  m.step = 3;  // less than a row
  EXPECT_THROW(image_to_float(m), InvalidArgument);
  EXPECT_THROW(image_to_float(sensor_msgs::Image()), InvalidArgument);
  std_msgs::Header h;
  EXPECT_THROW(float_to_image(cv::Mat(2, 2, CV_32FC1), h, enc::RGB8), InvalidArgument);
  EXPECT_THROW(float_to_image(cv::Mat(2, 2, CV_32FC1), h, "no-such-encoding"), InvalidArgument);
}

TEST(ImageConversions, CameraInfoOfACameraModel) {
  CameraModel cam;
  cam.sensor_width = 640;
  cam.sensor_height = 480;
  cam.focal_length_px = 1000;
  sensor_msgs::CameraInfo info = to_camera_info(cam);
  EXPECT_EQ(info.width, 640u);
  EXPECT_EQ(info.height, 480u);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  EXPECT_DOUBLE_EQ(info.K[0], 1000.0);
  EXPECT_DOUBLE_EQ(info.K[2], 319.5);
  EXPECT_DOUBLE_EQ(info.P[6], 239.5);
  EXPECT_EQ(info.roi.width, 0u);  // full sensor
  cam.roi = cv::Rect(10, 20, 100, 50);
  info = to_camera_info(cam);
  EXPECT_EQ(info.width, 640u);  // intrinsics stay full-sensor (REP 104)
  EXPECT_EQ(info.roi.x_offset, 10u);
  EXPECT_EQ(info.roi.height, 50u);
  // The tracking camera's K through the same conversion: its own fy and principal point.
  cam.focal_length_y_px = 990;
  cam.principal_x = 321.25;
  cam.principal_y = 241.5;
  info = to_camera_info(cam);
  EXPECT_DOUBLE_EQ(info.K[4], 990.0);
  EXPECT_DOUBLE_EQ(info.K[2], 321.25);
  EXPECT_DOUBLE_EQ(info.K[5], 241.5);
  EXPECT_DOUBLE_EQ(info.P[5], 990.0);
  EXPECT_DOUBLE_EQ(info.P[2], 321.25);
  EXPECT_DOUBLE_EQ(info.P[6], 241.5);
}

TEST(ImageConversions, ImageToStageOfACameraModelIsItsOwnScale) {
  CameraModel cam;
  cam.focal_length_px = 2880;
  cam.focal_length_y_px = 1440;
  cam.working_distance_mm = 180;
  cam.motion_angle_deg = 90;
  const ImageToStage g = image_to_stage(cam);
  EXPECT_DOUBLE_EQ(g.px_per_mm, 16.0);
  EXPECT_DOUBLE_EQ(g.px_per_mm_rows, 8.0);
  EXPECT_DOUBLE_EQ(g.angle_deg, 90.0);
}

}  // namespace
}  // namespace erfinv_stage
