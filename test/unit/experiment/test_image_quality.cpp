#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <string>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/image_io.hpp"
#include "erfinv_stage/experiment/image_quality.hpp"

using namespace erfinv_stage;

namespace {
cv::Mat leaves(int k) {
  return read_image(std::string(ERFINV_TEST_DATA_DIR) + "/experiment/leaves_" +
                        std::to_string(k) + ".png",
                    ImageColour::Gray);
}
}  // namespace

// Reference values from scikit-image 0.19 on the same files:
// structural_similarity(a, b, gaussian_weights=True, sigma=1.5,
//                       use_sample_covariance=False, data_range=1), mean_squared_error(a, b).
TEST(ImageQuality, MatchesScikitImage) {
  const cv::Mat a = leaves(0), b = leaves(1);
  EXPECT_NEAR(structural_similarity(a, b), 0.09340705710795527, 1e-6);
  EXPECT_NEAR(mean_squared_error(a, b), 0.14991587895881392, 1e-7);  // float32 pixels
  // a[3:61, 10:54] in numpy: rows 3..60, columns 10..53.
  const ImageQuality q = image_quality(b, a, cv::Rect(10, 3, 44, 58));
  EXPECT_NEAR(q.ssim, 0.07237022350138292, 1e-6);
  cv::Mat e = a * 0.8 + 0.1;
  EXPECT_NEAR(structural_similarity(a, e), 0.9786177938352589, 1e-6);
}

TEST(ImageQuality, SeveralRegionsShareOneSsimMap) {
  const cv::Mat a = leaves(0), b = leaves(3);
  const std::vector<cv::Rect> regions{cv::Rect(0, 0, 64, 64), cv::Rect(24, 0, 16, 64),
                                      cv::Rect(3, 7, 40, 50)};
  const auto many = image_quality(b, a, regions);
  ASSERT_EQ(many.size(), 3u);
  for (std::size_t k = 0; k < regions.size(); ++k) {
    const ImageQuality one = image_quality(b, a, regions[k]);
    EXPECT_NEAR(many[k].ssim, one.ssim, 1e-12) << k;
    EXPECT_NEAR(many[k].ssim, structural_similarity(b(regions[k]), a(regions[k])), 1e-12) << k;
    EXPECT_EQ(many[k].mse, one.mse) << k;
  }
  EXPECT_TRUE(std::isnan(image_quality(b, a, regions, false)[1].ssim));
  EXPECT_THROW(image_quality(b, a, {cv::Rect(0, 0, 10, 64)}), InvalidArgument);
}

TEST(ImageQuality, IdenticalImages) {
  const cv::Mat a = leaves(2);
  const ImageQuality q = image_quality(a, a);
  EXPECT_EQ(q.mse, 0.0);
  EXPECT_TRUE(std::isinf(q.psnr));
  EXPECT_NEAR(q.ssim, 1.0, 1e-12);
}

TEST(ImageQuality, PsnrOfKnownMse) {
  const cv::Mat a(16, 16, CV_32F, cv::Scalar(0.5f)), b(16, 16, CV_32F, cv::Scalar(0.6f));
  EXPECT_NEAR(mean_squared_error(a, b), 0.01, 1e-8);
  EXPECT_NEAR(psnr_from_mse(0.01), 20.0, 1e-12);
}

TEST(ImageQuality, InteriorRegionDropsKernelHalfLength) {
  EXPECT_EQ(interior_region(cv::Size(256, 128), cv::Size(49, 1)), cv::Rect(24, 0, 208, 128));
  EXPECT_EQ(interior_region(cv::Size(64, 64), cv::Size(5, 3)), cv::Rect(2, 1, 60, 62));
  EXPECT_THROW(interior_region(cv::Size(40, 64), cv::Size(41, 1)), InvalidArgument);
}

TEST(ImageQuality, RejectsBadImages) {
  const cv::Mat a(16, 16, CV_32F, cv::Scalar(0.5f));
  EXPECT_THROW(image_quality(a, cv::Mat(16, 15, CV_32F, cv::Scalar(0))), InvalidArgument);
  EXPECT_THROW(image_quality(cv::Mat(), a), InvalidArgument);
  EXPECT_THROW(image_quality(cv::Mat(16, 16, CV_32FC3), a), InvalidArgument);
  EXPECT_THROW(image_quality(a, a, cv::Rect(8, 8, 16, 16)), InvalidArgument);
  EXPECT_THROW(structural_similarity(cv::Mat(8, 8, CV_32F), cv::Mat(8, 8, CV_32F)),
               InvalidArgument);
}
