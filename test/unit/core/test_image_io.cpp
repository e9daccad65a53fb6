#include "erfinv_stage/core/image_io.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <fstream>
#include <string>

using namespace erfinv_stage;

namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "erfinv_image_io_" + name;
}

cv::Mat ramp(int rows, int cols, int channels) {
  cv::Mat m(rows, cols, CV_32FC(channels));
  cv::RNG rng(7);
  rng.fill(m, cv::RNG::UNIFORM, 0.0, 1.0);
  return m;
}

}  // namespace

TEST(ImageIo, FloatTiffRoundTripsExactly) {
  cv::Mat img = ramp(13, 17, 1);
  img.at<float>(0, 0) = -0.25f;  // unscaled: values outside [0,1] survive
  img.at<float>(1, 1) = 3.5f;
  const std::string p = temp_path("rt.tiff");
  write_image(p, img);
  const cv::Mat back = read_image(p);
  ASSERT_EQ(back.type(), CV_32FC1);
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);
  std::remove(p.c_str());
}

TEST(ImageIo, ColourTiffKeepsOrConvertsToGray) {
  const cv::Mat img = ramp(8, 9, 3);
  const std::string p = temp_path("c.tif");
  write_image(p, img);
  const cv::Mat keep = read_image(p);
  ASSERT_EQ(keep.type(), CV_32FC3);
  EXPECT_EQ(cv::norm(keep, img, cv::NORM_INF), 0.0);
  const cv::Mat gray = read_image(p, ImageColour::Gray);
  ASSERT_EQ(gray.type(), CV_32FC1);
  const cv::Vec3f px = img.at<cv::Vec3f>(2, 3);  // BGR
  EXPECT_NEAR(gray.at<float>(2, 3), 0.114f * px[0] + 0.587f * px[1] + 0.299f * px[2], 1e-5);
  std::remove(p.c_str());
}

TEST(ImageIo, IntegerFilesAreScaledToUnitRange) {
  cv::Mat u8(2, 2, CV_8UC1, cv::Scalar(255));
  u8.at<uchar>(0, 0) = 0;
  u8.at<uchar>(0, 1) = 51;
  const std::string p8 = temp_path("u8.png");
  ASSERT_TRUE(cv::imwrite(p8, u8));
  const cv::Mat f8 = read_image(p8);
  EXPECT_FLOAT_EQ(f8.at<float>(0, 0), 0.f);
  EXPECT_FLOAT_EQ(f8.at<float>(0, 1), 0.2f);
  EXPECT_FLOAT_EQ(f8.at<float>(1, 1), 1.f);

  cv::Mat u16(1, 2, CV_16UC1, cv::Scalar(65535));
  u16.at<uint16_t>(0, 0) = 13107;
  const std::string p16 = temp_path("u16.png");
  ASSERT_TRUE(cv::imwrite(p16, u16));
  const cv::Mat f16 = read_image(p16);
  EXPECT_FLOAT_EQ(f16.at<float>(0, 0), 0.2f);
  EXPECT_FLOAT_EQ(f16.at<float>(0, 1), 1.f);
  std::remove(p8.c_str());
  std::remove(p16.c_str());
}

TEST(ImageIo, PngWriteClipsAndQuantises) {
  cv::Mat img(1, 3, CV_32FC1);
  img.at<float>(0, 0) = -1.f;
  img.at<float>(0, 1) = 0.5f;
  img.at<float>(0, 2) = 2.f;
  const std::string p = temp_path("clip.png");
  write_image(p, img);
  const cv::Mat raw = cv::imread(p, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(raw.at<uint16_t>(0, 0), 0);
  EXPECT_EQ(raw.at<uint16_t>(0, 1), 32768);
  EXPECT_EQ(raw.at<uint16_t>(0, 2), 65535);
  write_image(p, img, 8);
  EXPECT_EQ(cv::imread(p, cv::IMREAD_UNCHANGED).type(), CV_8UC1);
  std::remove(p.c_str());
}

TEST(ImageIo, KernelCsvAndTiffRoundTrip) {
  cv::Mat k(3, 5, CV_32F);
  cv::RNG rng(3);
  rng.fill(k, cv::RNG::UNIFORM, 0.0, 1.0);
  k.at<float>(1, 2) = 1e-30f;
  for (const std::string name : {"k.csv", "k.tiff"}) {
    const std::string p = temp_path(name);
    write_kernel(p, k);
    const cv::Mat back = read_kernel(p);
    ASSERT_EQ(back.size(), k.size()) << name;
    EXPECT_EQ(cv::norm(back, k, cv::NORM_INF), 0.0) << name;
    std::remove(p.c_str());
  }
}

TEST(ImageIo, KernelCsvErrorsNameFileAndLine) {
  const std::string p = temp_path("bad.csv");
  auto expect_error = [&](const std::string& text, const std::string& needle) {
    std::ofstream(p) << text;
    try {
      read_kernel(p);
      FAIL() << "no error for: " << text;
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(p), std::string::npos) << msg;
      EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    }
  };
  expect_error("0.1,0.2\n0.3\n", "line 2 has 1 values");
  expect_error("0.1,abc\n", "'abc' is not a number");
  expect_error("0.1,0.2,\n", "ends with a comma");
  expect_error("# only a comment\n", "no kernel values");
  std::ofstream(p) << "# header\n 0.25, 0.5 ,0.25\n\n";
  const cv::Mat k = read_kernel(p);
  ASSERT_EQ(k.size(), cv::Size(3, 1));
  EXPECT_FLOAT_EQ(k.at<float>(0, 1), 0.5f);
  std::remove(p.c_str());
  EXPECT_THROW(read_kernel(temp_path("missing.csv")), std::runtime_error);
  EXPECT_THROW(read_image(temp_path("missing.png")), std::runtime_error);
}

TEST(ImageIo, FullScaleOfEachDepth) {
  EXPECT_EQ(full_scale(CV_8U), 255.0);
  EXPECT_EQ(full_scale(CV_16U), 65535.0);
  EXPECT_EQ(full_scale(CV_32F), 1.0);
  EXPECT_EQ(full_scale(CV_64F), 1.0);
  EXPECT_EQ(full_scale(CV_16S), 0.0);  // not an image the core takes
  EXPECT_EQ(full_scale(CV_8S), 0.0);
}
