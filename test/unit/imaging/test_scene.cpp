#include <gtest/gtest.h>

#include <fstream>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/imaging/scene.hpp"

using namespace erfinv_stage;

TEST(Scene, DefaultIsTheSolvayImageLargerThanTheLabSensor) {
  // visp-images-data is in scripts/packages.txt; without it the mock camera has no default.
  ASSERT_TRUE(std::ifstream(default_scene_path()).good()) << default_scene_path();
  cv::Mat s = load_scene(default_scene_path());
  EXPECT_EQ(s.size(), cv::Size(2126, 1463));
  EXPECT_EQ(s.type(), CV_32FC1);
  EXPECT_NO_THROW(validate_scene(s));
  cv::Mat small = load_scene(default_scene_path(), 0.25);
  EXPECT_NEAR(small.cols, 2126 * 0.25, 1);
  EXPECT_NEAR(small.rows, 1463 * 0.25, 1);
  EXPECT_NEAR(cv::mean(small)[0], cv::mean(s)[0], 0.01);  // INTER_AREA keeps the mean
}

TEST(Scene, MissingFileAndBadScaleThrow) {
  EXPECT_THROW(load_scene("/nonexistent/scene.png"), std::runtime_error);
  EXPECT_THROW(load_scene(default_scene_path(), 0.0), InvalidArgument);
  EXPECT_THROW(load_scene(default_scene_path(), 1e-5), InvalidArgument);  // no pixel left
}

TEST(Scene, GeneratedScenesAreDeterministicTexturedAndInRange) {
  for (const auto& kind : generated_scene_names()) {
    cv::Mat a = generate_scene(kind, cv::Size(200, 150), 3);
    EXPECT_EQ(a.size(), cv::Size(200, 150)) << kind;
    EXPECT_NO_THROW(validate_scene(a)) << kind;
    cv::Scalar mean, sd;
    cv::meanStdDev(a, mean, sd);
    EXPECT_GT(sd[0], 0.05) << kind << " has too little texture";
    EXPECT_EQ(cv::norm(a, generate_scene(kind, cv::Size(200, 150), 3), cv::NORM_INF), 0.0) << kind;
  }
  EXPECT_GT(cv::norm(generate_scene("texture", cv::Size(64, 64), 1),
                     generate_scene("texture", cv::Size(64, 64), 2), cv::NORM_INF), 0.0);
  EXPECT_THROW(generate_scene("clouds", cv::Size(10, 10)), InvalidArgument);
  EXPECT_THROW(generate_scene("texture", cv::Size(0, 10)), InvalidArgument);
}

TEST(Scene, ValidateRejectsEmptyWrongTypeAndOutOfRange) {
  EXPECT_THROW(validate_scene(cv::Mat()), InvalidArgument);
  EXPECT_THROW(validate_scene(cv::Mat(4, 4, CV_8UC1, cv::Scalar(3))), InvalidArgument);
  EXPECT_THROW(validate_scene(cv::Mat(4, 4, CV_32FC1, cv::Scalar(1.5))), InvalidArgument);
  cv::Mat nan(4, 4, CV_32FC1, cv::Scalar(0.5));
  nan.at<float>(1, 1) = NAN;
  EXPECT_THROW(validate_scene(nan), InvalidArgument);
}
