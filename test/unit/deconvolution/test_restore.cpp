// restore(): the one Richardson-Lucy entry point of the nodes. It runs richardson_lucy with the
// node options (the same result), refuses what richardson_lucy would normalise or ignore (a PSF
// that does not sum to 1, options out of the node bounds), and stops between iterations when
// cancelled (both engines).
#include "erfinv_stage/deconvolution/restore.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <string>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/deconvolution/richardson_lucy.hpp"

using namespace erfinv_stage;

namespace {

cv::Mat scene(int rows, int cols) {
  cv::Mat m(rows, cols, CV_32F);
  cv::RNG rng(3);
  rng.fill(m, cv::RNG::UNIFORM, 0.1, 0.9);
  cv::GaussianBlur(m, m, cv::Size(5, 5), 1.0);
  return m;
}

cv::Mat row_psf(int taps) {
  cv::Mat k(1, taps, CV_32F);
  for (int i = 0; i < taps; ++i) k.at<float>(0, i) = 1.0f + i;
  return k / cv::sum(k)[0];
}

cv::Mat disc_psf() {  // 2-D, not separable: the DFT engine
  cv::Mat k(7, 7, CV_32F, cv::Scalar(0));
  cv::circle(k, cv::Point(3, 3), 3, cv::Scalar(1), -1);
  k.at<float>(0, 0) = 0.5f;
  return k / cv::sum(k)[0];
}

cv::Mat blurred(const cv::Mat& psf) {
  cv::Mat out;
  cv::filter2D(scene(40, 60), out, CV_32F, psf, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  return out;
}

TEST(Restore, DefaultsAreTheNodeDefaults) {
  const RestoreOptions o;
  EXPECT_EQ(o.iterations, 30);
  EXPECT_EQ(o.boundary, RlBoundary::Symmetric);
  EXPECT_EQ(o.damping, 0.0);
  EXPECT_FALSE(o.accelerate);
  EXPECT_EQ(o.init, RlInit::Constant);
  EXPECT_EQ(o.threads, 0);
  EXPECT_NO_THROW(validate(o));
}

TEST(Restore, OptionNamesBothWays) {
  for (RlInit i : {RlInit::Constant, RlInit::Observed}) EXPECT_EQ(parse_rl_init(to_string(i)), i);
  EXPECT_EQ(to_string(RlInit::Observed), "observed");
  EXPECT_THROW(parse_rl_init("zeros"), InvalidArgument);
  EXPECT_THROW(parse_rl_boundary("mirror"), InvalidArgument);
}

TEST(Restore, SameAsRichardsonLucyWithTheseOptions) {
  for (const cv::Mat& psf : {row_psf(9), disc_psf()}) {
    const cv::Mat observed = blurred(psf);
    RestoreOptions o;
    o.iterations = 12;
    o.boundary = RlBoundary::Periodic;
    o.damping = 0.01;
    o.accelerate = true;
    o.init = RlInit::Observed;
    const RestoreResult r = restore(observed, psf, o);
    RlOptions rl;
    rl.iterations = 12;
    rl.boundary = RlBoundary::Periodic;
    rl.damping = 0.01;
    rl.accelerate = true;
    rl.init = RlInit::Observed;
    const RlResult ref = richardson_lucy(observed, psf, rl);
    ASSERT_EQ(r.image.size(), observed.size());
    EXPECT_EQ(r.image.type(), CV_32FC1);
    EXPECT_EQ(cv::norm(r.image, ref.image, cv::NORM_INF), 0.0) << ref.engine;
    EXPECT_EQ(r.iterations, 12);
    EXPECT_FALSE(r.cancelled);
    EXPECT_EQ(r.engine, ref.engine);
    EXPECT_GE(r.seconds, 0.0);
    EXPECT_GT(cv::norm(r.image, observed, cv::NORM_INF), 1e-3) << "nothing was restored";
  }
}

TEST(Restore, ColourImagesPerChannel) {
  const cv::Mat psf = row_psf(5);
  std::vector<cv::Mat> ch{blurred(psf), blurred(psf) * 0.5, blurred(psf) * 0.25};
  cv::Mat bgr;
  cv::merge(ch, bgr);
  const RestoreResult r = restore(bgr, psf, RestoreOptions{});
  ASSERT_EQ(r.image.channels(), 3);
  cv::Mat first;
  cv::extractChannel(r.image, first, 0);
  EXPECT_LE(cv::norm(first, restore(ch[0], psf, RestoreOptions{}).image, cv::NORM_INF), 1e-6);
}

TEST(Restore, RefusesAPsfThatDoesNotSumToOne) {
  const cv::Mat psf = row_psf(9);
  const cv::Mat observed = blurred(psf);
  try {
    restore(observed, psf * 0.5, RestoreOptions{});
    FAIL() << "a PSF summing to 0.5 was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.parameter(), "psf kernel sum");
    EXPECT_NEAR(e.value(), 0.5, 1e-6);
  }
  // richardson_lucy itself normalises it with a warning: restore() is the strict door.
  EXPECT_EQ(richardson_lucy(observed, psf * 0.5, RlOptions{}).warnings.size(), 1u);
}

TEST(Restore, RefusesBadImagesAndPsfs) {
  const cv::Mat psf = row_psf(9);
  const RestoreOptions o;
  EXPECT_THROW(restore(cv::Mat(), psf, o), InvalidArgument);
  cv::Mat nan = blurred(psf);
  nan.at<float>(3, 4) = NAN;
  EXPECT_THROW(restore(nan, psf, o), InvalidArgument);
  cv::Mat u8;
  blurred(psf).convertTo(u8, CV_8U, 255);
  EXPECT_THROW(restore(u8, psf, o), InvalidArgument);
  EXPECT_THROW(restore(blurred(psf), cv::Mat(), o), InvalidArgument);
  cv::Mat negative = psf.clone();
  negative.at<float>(0, 0) = -0.01f;
  negative.at<float>(0, 1) += 0.01f;
  EXPECT_THROW(restore(blurred(psf), negative, o), InvalidArgument);
  const cv::Mat wide(1, 61, CV_32F, cv::Scalar(1.0 / 61));  // wider than the 60 px image
  EXPECT_THROW(restore(blurred(psf), wide, o), InvalidArgument);
}

TEST(Restore, OptionsOutOfTheNodeBoundsAreRefusedByName) {
  auto refused = [](RestoreOptions o, const std::string& name) {
    try {
      validate(o);
    } catch (const InvalidArgument& e) {
      return e.parameter() == name;
    }
    return false;
  };
  RestoreOptions o;
  o.iterations = 0;
  EXPECT_TRUE(refused(o, "iterations"));
  o.iterations = kMaxRestoreIterations + 1;
  EXPECT_TRUE(refused(o, "iterations"));
  o = RestoreOptions{};
  o.damping = -0.1;
  EXPECT_TRUE(refused(o, "damping"));
  o.damping = kMaxRestoreDamping * 2;
  EXPECT_TRUE(refused(o, "damping"));
  o = RestoreOptions{};
  o.threads = kMaxRestoreThreads + 1;
  EXPECT_TRUE(refused(o, "threads"));
  o.iterations = kMaxRestoreIterations + 1;
  EXPECT_THROW(restore(blurred(row_psf(3)), row_psf(3), o), InvalidArgument);
}

// Both engines stop between iterations once `cancelled` says so, and give no image.
TEST(Restore, CancelStopsBetweenIterations) {
  for (const cv::Mat& psf : {row_psf(9), disc_psf()}) {
    const cv::Mat observed = blurred(psf);
    std::atomic<int> polls{0};
    RestoreOptions o;
    o.iterations = 50;
    o.threads = 1;  // the row engine polls every row's iterations: count them on one thread
    o.cancelled = [&] { return ++polls > 3; };
    const RestoreResult r = restore(observed, psf, o);
    EXPECT_TRUE(r.cancelled) << r.engine;
    EXPECT_TRUE(r.image.empty()) << r.engine;
    EXPECT_EQ(r.iterations, 3) << r.engine;
    EXPECT_EQ(polls.load(), 4) << r.engine << ": it went on after the cancel";
  }
}

TEST(Restore, NotCancelledRunsEveryIteration) {
  RestoreOptions o;
  o.iterations = 7;
  o.cancelled = [] { return false; };
  const RestoreResult r = restore(blurred(disc_psf()), disc_psf(), o);
  EXPECT_FALSE(r.cancelled);
  EXPECT_EQ(r.iterations, 7);
  EXPECT_FALSE(r.image.empty());
}

}  // namespace
