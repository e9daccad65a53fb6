// evaluate_capture: the coordinator's restoration through restore(): the expected and the
// refined PSF, clipped to [0, 1], scored against the latent view; bad input refused; a cancel
// reported, not passed off as a restoration.
#include "erfinv_stage/experiment/capture_evaluation.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/experiment/image_quality.hpp"

namespace erfinv_stage {
namespace {

cv::Mat latent() {
  cv::Mat m(48, 64, CV_32F);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) m.at<float>(r, c) = ((c / 5) % 2) ? 0.85f : 0.1f;
  return m;
}

cv::Mat box(int taps) { return cv::Mat(1, taps, CV_32F, cv::Scalar(1.0 / taps)); }

cv::Mat blur(const cv::Mat& image, const cv::Mat& psf) {
  cv::Mat out;
  cv::filter2D(image, out, CV_32F, psf, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  return out;
}

TEST(CaptureEvaluation, ScoresBothPsfsAgainstTheLatentView) {
  const cv::Mat sharp = latent(), right = box(9), wrong = box(3);
  const cv::Mat blurred = blur(sharp, right);
  RestoreOptions o;
  o.iterations = 40;
  const CaptureEvaluation e = evaluate_capture(blurred, sharp, wrong, "expected", right, "measured", o);
  ASSERT_EQ(e.restorations.size(), 2u);
  EXPECT_FALSE(e.cancelled);
  EXPECT_EQ(e.restorations[0].psf_source, "expected");
  EXPECT_EQ(e.restorations[1].psf_source, "measured");
  EXPECT_DOUBLE_EQ(e.mse_blurred, mean_squared_error(blurred, sharp));
  for (const Restoration& r : e.restorations) {
    EXPECT_EQ(r.iterations, 40);
    double lo, hi;
    cv::minMaxLoc(r.image, &lo, &hi);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 1.0);  // clipped to the sensor's range
    EXPECT_DOUBLE_EQ(r.mse, mean_squared_error(r.image, sharp));
  }
  // The right PSF restores, the wrong one much less.
  EXPECT_LT(e.restorations[1].mse, 0.5 * e.mse_blurred);
  EXPECT_LT(e.restorations[1].mse, e.restorations[0].mse);
  // It is restore()'s result, clipped.
  const RestoreResult direct = restore(blurred, right, o);
  cv::Mat clipped;
  cv::min(cv::max(direct.image, 0.0), 1.0, clipped);
  EXPECT_EQ(cv::norm(clipped, e.restorations[1].image, cv::NORM_INF), 0.0);
}

TEST(CaptureEvaluation, ClippedToTheSensorRange) {
  const cv::Mat bright = blur(latent(), box(7)) * 1.5;  // up to 1.27: the restoration goes beyond 1
  const RestoreOptions o;
  double lo, hi;
  cv::minMaxLoc(restore(bright, box(7), o).image, &lo, &hi);
  ASSERT_GT(hi, 1.0);
  const CaptureEvaluation e = evaluate_capture(bright, cv::Mat(), box(7), "expected", cv::Mat(), "", o);
  cv::minMaxLoc(e.restorations[0].image, &lo, &hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_EQ(hi, 1.0);
}

TEST(CaptureEvaluation, WithoutLatentOrRefinedPsf) {
  const cv::Mat blurred = blur(latent(), box(5));
  const CaptureEvaluation e =
      evaluate_capture(blurred, cv::Mat(), box(5), "expected", cv::Mat(), "", RestoreOptions{});
  ASSERT_EQ(e.restorations.size(), 1u);
  EXPECT_TRUE(std::isnan(e.mse_blurred));
  EXPECT_TRUE(std::isnan(e.restorations[0].mse));
  EXPECT_TRUE(std::isnan(e.restorations[0].psnr));
}

TEST(CaptureEvaluation, BadInputIsRefused) {
  const cv::Mat blurred = blur(latent(), box(5));
  const RestoreOptions o;
  EXPECT_THROW(evaluate_capture(cv::Mat(), cv::Mat(), box(5), "expected", cv::Mat(), "", o),
               InvalidArgument);
  cv::Mat u8;
  blurred.convertTo(u8, CV_8U, 255);
  EXPECT_THROW(evaluate_capture(u8, cv::Mat(), box(5), "expected", cv::Mat(), "", o), InvalidArgument);
  EXPECT_THROW(evaluate_capture(blurred, latent()(cv::Rect(0, 0, 10, 10)), box(5), "expected",
                                cv::Mat(), "", o),
               InvalidArgument);
  EXPECT_THROW(evaluate_capture(blurred, cv::Mat(), box(5) * 2, "expected", cv::Mat(), "", o),
               InvalidArgument);  // a PSF summing to 2
  RestoreOptions many;
  many.iterations = kMaxRestoreIterations + 1;
  EXPECT_THROW(evaluate_capture(blurred, cv::Mat(), box(5), "expected", cv::Mat(), "", many),
               InvalidArgument);
}

TEST(CaptureEvaluation, ACancelledRestorationIsNotKept) {
  const cv::Mat blurred = blur(latent(), box(5));
  RestoreOptions o;
  o.iterations = 30;
  std::atomic<bool> cancel{false};
  o.cancelled = [&] { return cancel.load(); };
  const CaptureEvaluation done = evaluate_capture(blurred, latent(), box(5), "expected", box(5), "measured", o);
  EXPECT_FALSE(done.cancelled);
  EXPECT_EQ(done.restorations.size(), 2u);
  cancel = true;
  const CaptureEvaluation e = evaluate_capture(blurred, latent(), box(5), "expected", box(5), "measured", o);
  EXPECT_TRUE(e.cancelled);
  EXPECT_TRUE(e.restorations.empty());
}

}  // namespace
}  // namespace erfinv_stage
