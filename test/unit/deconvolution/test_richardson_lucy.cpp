#include "erfinv_stage/deconvolution/richardson_lucy.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "erfinv_stage/core/errors.hpp"
#include "reference_rl.hpp"

using namespace erfinv_stage;
using erfinv_stage::test::reference_rl;

namespace {

// A smooth positive scene with edges, in [0.05, 0.95].
cv::Mat scene(int rows, int cols, int seed = 1) {
  cv::Mat m(rows, cols, CV_32F);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0.05, 0.95);
  cv::GaussianBlur(m, m, cv::Size(3, 3), 0.8);
  cv::rectangle(m, cv::Rect(cols / 4, rows / 3, cols / 3, rows / 3), cv::Scalar(0.9), -1);
  return m;
}

// Asymmetric kernels so that a flipped or shifted kernel would be caught.
cv::Mat row_kernel(int taps) {
  cv::Mat k(1, taps, CV_32F);
  for (int i = 0; i < taps; ++i) k.at<float>(0, i) = 1.0f + 0.5f * i + 0.1f * (i % 3);
  return k / cv::sum(k)[0];
}
// Symmetric (odd taps, a[m] == a[k-1-m]): the row engine folds it.
cv::Mat symmetric_row_kernel(int taps) {
  cv::Mat k(1, taps, CV_32F);
  for (int i = 0; i < taps; ++i) k.at<float>(0, i) = 1.0f + std::min(i, taps - 1 - i) * 0.7f;
  return k / cv::sum(k)[0];
}
cv::Mat kernel_2d(int rows, int cols) {
  cv::Mat k(rows, cols, CV_32F);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) k.at<float>(r, c) = 1.0f + r + 0.3f * c * c + 0.2f * ((r + c) % 2);
  return k / cv::sum(k)[0];
}
// The observed image: the scene blurred (periodic, as a generic model) plus a little offset.
cv::Mat blur(const cv::Mat& latent, const cv::Mat& k) {
  RlOptions o;
  o.boundary = RlBoundary::Periodic;
  test::RefModel m{test::from_mat(k), RlBoundary::Periodic, (k.rows - 1) / 2, (k.cols - 1) / 2};
  cv::Mat out;
  test::to_mat(m.forward(test::from_mat(latent))).convertTo(out, CV_32F);
  return out;
}

double max_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat a64, b64;
  a.convertTo(a64, CV_64F);
  b.convertTo(b64, CV_64F);
  return cv::norm(a64, b64, cv::NORM_INF);
}

double mse(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat a64, b64;
  a.convertTo(a64, CV_64F);
  b.convertTo(b64, CV_64F);
  return cv::norm(a64, b64, cv::NORM_L2SQR) / a.total();
}

struct KernelCase {
  std::string name;
  cv::Mat kernel;
  RlEngine engine;
  RlRowConvolution conv;
};

KernelCase kcase(const std::string& n, cv::Mat k, RlEngine e = RlEngine::Auto,
                 RlRowConvolution c = RlRowConvolution::Auto) {
  return {n, k, e, c};
}

std::vector<KernelCase> kernel_cases() {
  return {kcase("row7", row_kernel(7)),
          kcase("row4_even", row_kernel(4)),
          kcase("row9_symmetric", symmetric_row_kernel(9)),
          kcase("col11_symmetric", symmetric_row_kernel(11).t()),
          kcase("row9_fft", row_kernel(9), RlEngine::Rows, RlRowConvolution::Fft),
          kcase("col5", row_kernel(5).t()),
          kcase("row7_dft", row_kernel(7), RlEngine::Dft),
          kcase("k5x4", kernel_2d(5, 4)),
          kcase("k3x6", kernel_2d(3, 6)),
          kcase("separable5x6", cv::Mat(row_kernel(5).t() * row_kernel(6)))};
}

}  // namespace

class ReferenceAgreement
    : public ::testing::TestWithParam<std::tuple<RlBoundary, int /*kernel case*/>> {};

TEST_P(ReferenceAgreement, MatchesDoublePrecisionOracle) {
  const RlBoundary b = std::get<0>(GetParam());
  const KernelCase kc = kernel_cases()[std::get<1>(GetParam())];
  const cv::Mat latent = scene(19, 23);
  const cv::Mat g = blur(latent, kc.kernel);
  RlOptions o;
  o.iterations = 8;
  o.boundary = b;
  o.engine = kc.engine;
  o.row_convolution = kc.conv;
  const RlResult r = richardson_lucy(g, kc.kernel, o);
  const cv::Mat ref = reference_rl(g, kc.kernel, o);
  EXPECT_LT(max_abs_diff(r.image, ref), 2e-5) << kc.name << " " << to_string(b) << " " << r.engine;
  EXPECT_EQ(r.iterations, 8);
  EXPECT_TRUE(r.warnings.empty());
}

INSTANTIATE_TEST_SUITE_P(
    AllBoundaries, ReferenceAgreement,
    ::testing::Combine(::testing::Values(RlBoundary::Zero, RlBoundary::Symmetric,
                                         RlBoundary::Periodic, RlBoundary::Taper),
                       ::testing::Range(0, 10)),
    [](const auto& info) {
      return to_string(std::get<0>(info.param)) + "_" + kernel_cases()[std::get<1>(info.param)].name;
    });

class OptionAgreement : public ::testing::TestWithParam<std::tuple<RlBoundary, bool /*2-D*/>> {};

TEST_P(OptionAgreement, DampingWeightsReadoutInitAccelerationMatchOracle) {
  const RlBoundary b = std::get<0>(GetParam());
  const cv::Mat k = std::get<1>(GetParam()) ? kernel_2d(3, 5) : row_kernel(6);
  const cv::Mat latent = scene(17, 21, 3);
  cv::Mat g = blur(latent, k);
  cv::Mat noise(g.size(), CV_32F);
  cv::RNG(5).fill(noise, cv::RNG::NORMAL, 0.0, 0.02);
  g += noise;
  cv::Mat w(g.size(), CV_32F, cv::Scalar(1.0));
  w.at<float>(4, 7) = 0;  // a bad pixel ...
  w.at<float>(10, 0) = 0;
  w.at<float>(2, 3) = 0.5f;
  cv::Mat g_bad = g.clone();
  g_bad.at<float>(4, 7) = NAN;  // ... whose value must not matter

  struct Variant {
    const char* name;
    RlOptions o;
    bool weights;
  };
  std::vector<Variant> vs;
  RlOptions base;
  base.iterations = 7;
  base.boundary = b;
  {
    Variant v{"damping", base, false};
    v.o.damping = 0.05;
    vs.push_back(v);
  }
  {
    Variant v{"weights", base, true};
    vs.push_back(v);
  }
  {
    Variant v{"readout+observed", base, false};
    v.o.readout = 0.1;
    v.o.init = RlInit::Observed;
    vs.push_back(v);
  }
  {
    Variant v{"accelerate", base, false};
    v.o.accelerate = true;
    vs.push_back(v);
  }
  {
    Variant v{"all", base, true};
    v.o.damping = 0.02;
    v.o.readout = 0.05;
    v.o.accelerate = true;
    v.o.init = RlInit::Observed;
    vs.push_back(v);
  }
  for (const Variant& v : vs) {
    const cv::Mat in = v.weights ? g_bad : g;
    const RlResult r = richardson_lucy(in, k, v.o, v.weights ? w : cv::Mat());
    const cv::Mat ref = reference_rl(g, k, v.o, v.weights ? w : cv::Mat(), k.rows == 1);
    EXPECT_TRUE(cv::checkRange(r.image)) << v.name;
    EXPECT_LT(max_abs_diff(r.image, ref), 5e-5) << v.name << " " << to_string(b);
  }
}

INSTANTIATE_TEST_SUITE_P(AllBoundaries, OptionAgreement,
                         ::testing::Combine(::testing::Values(RlBoundary::Zero,
                                                              RlBoundary::Symmetric,
                                                              RlBoundary::Periodic,
                                                              RlBoundary::Taper),
                                            ::testing::Bool()),
                         [](const auto& info) {
                           return to_string(std::get<0>(info.param)) +
                                  (std::get<1>(info.param) ? "_2d" : "_rows");
                         });

TEST(RichardsonLucy, ColourIsRestoredPerChannel) {
  const cv::Mat k = row_kernel(5);
  std::vector<cv::Mat> ch = {blur(scene(12, 16, 1), k), blur(scene(12, 16, 2), k),
                             blur(scene(12, 16, 3), k)};
  cv::Mat colour;
  cv::merge(ch, colour);
  for (RlBoundary b : {RlBoundary::Zero, RlBoundary::Symmetric}) {
    RlOptions o;
    o.iterations = 6;
    o.boundary = b;
    const RlResult r = richardson_lucy(colour, k, o);
    ASSERT_EQ(r.image.type(), CV_32FC3);
    std::vector<cv::Mat> out;
    cv::split(r.image, out);
    for (int c = 0; c < 3; ++c) EXPECT_LT(max_abs_diff(out[c], reference_rl(ch[c], k, o)), 2e-5);
    // 2-D engine on the colour image too
    o.engine = RlEngine::Dft;
    EXPECT_LT(max_abs_diff(richardson_lucy(colour, k, o).image, r.image), 2e-5);
  }
}

TEST(RichardsonLucy, PeriodicConservesFluxAndSymmetricConservesReblurredFlux) {
  const cv::Mat latent = scene(24, 30);
  for (const cv::Mat& k : {row_kernel(7), kernel_2d(5, 3)}) {
    const cv::Mat g = blur(latent, k);
    RlOptions o;
    o.iterations = 15;
    o.boundary = RlBoundary::Periodic;
    const RlResult r = richardson_lucy(g, k, o);
    EXPECT_NEAR(cv::sum(r.image)[0] / cv::sum(g)[0], 1.0, 1e-5);
    o.boundary = RlBoundary::Symmetric;
    const RlResult s = richardson_lucy(g, k, o);
    test::RefModel m{test::from_mat(k), RlBoundary::Symmetric, (k.rows - 1) / 2, (k.cols - 1) / 2};
    const cv::Mat hb = test::to_mat(m.forward(test::from_mat(s.image)));
    EXPECT_NEAR(cv::sum(hb)[0] / cv::sum(g)[0], 1.0, 1e-5);
  }
}

TEST(RichardsonLucy, EstimateStaysNonNegative) {
  cv::Mat g = blur(scene(16, 20), row_kernel(5));
  cv::Mat noise(g.size(), CV_32F);
  cv::RNG(9).fill(noise, cv::RNG::NORMAL, 0.0, 0.3);  // strong noise: negative pixels
  g += noise;
  double lo = 0;
  cv::minMaxLoc(g, &lo);
  ASSERT_LT(lo, 0);
  for (RlBoundary b : {RlBoundary::Zero, RlBoundary::Symmetric, RlBoundary::Periodic}) {
    RlOptions o;
    o.boundary = b;
    o.iterations = 10;
    o.accelerate = true;
    o.init = RlInit::Observed;
    for (const cv::Mat& k : {row_kernel(5), kernel_2d(3, 3)}) {
      const RlResult r = richardson_lucy(g, k, o);
      double mn = 0;
      cv::minMaxLoc(r.image, &mn);
      EXPECT_GE(mn, 0.0) << to_string(b);
      EXPECT_TRUE(cv::checkRange(r.image));
    }
  }
}

TEST(RichardsonLucy, MseFallsOverTheFirstIterationsNoiseFree) {
  const cv::Mat latent = scene(40, 48, 4);
  const cv::Mat k = row_kernel(9);
  const cv::Mat g = blur(latent, k);
  for (RlEngine e : {RlEngine::Rows, RlEngine::Dft}) {
    double prev = mse(g, latent);
    for (int n = 1; n <= 6; ++n) {
      RlOptions o;
      o.iterations = n;
      o.boundary = RlBoundary::Periodic;
      o.init = RlInit::Observed;
      o.engine = e;
      const double m = mse(richardson_lucy(g, k, o).image, latent);
      EXPECT_LT(m, prev) << "iteration " << n;
      prev = m;
    }
  }
}

TEST(RichardsonLucy, AccelerationReachesPlainMseInFewerIterations) {
  const cv::Mat latent = scene(40, 48, 6);
  for (const cv::Mat& k : {row_kernel(11), kernel_2d(5, 5)}) {
    const cv::Mat g = blur(latent, k);
    RlOptions o;
    o.boundary = RlBoundary::Periodic;
    o.iterations = 40;
    const double plain = mse(richardson_lucy(g, k, o).image, latent);
    o.accelerate = true;
    int needed = -1;
    for (int n = 5; n <= 40; n += 5) {
      o.iterations = n;
      const RlResult r = richardson_lucy(g, k, o);
      EXPECT_EQ(r.acceleration_fallbacks, 0);
      if (mse(r.image, latent) <= plain) {
        needed = n;
        break;
      }
    }
    EXPECT_GT(needed, 0);
    EXPECT_LE(needed, 20) << "accelerated RL needed " << needed << " of 40 plain iterations";
  }
}

TEST(RichardsonLucy, StoppingRuleEndsEarly) {
  const cv::Mat k = kernel_2d(3, 3);
  const cv::Mat g = blur(scene(20, 20), k);
  RlOptions o;
  o.iterations = 500;
  o.boundary = RlBoundary::Periodic;
  o.stop_relative_change = 1e-3;
  const RlResult r = richardson_lucy(g, k, o);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, 500);
  EXPECT_GT(r.iterations, 1);
  o.stop_relative_change = 0;
  o.iterations = 20;
  EXPECT_FALSE(richardson_lucy(g, k, o).converged);
}

TEST(RichardsonLucy, ThreadCountAndRowConvolutionDoNotChangeTheResult) {
  const cv::Mat k = row_kernel(31);
  const cv::Mat g = blur(scene(32, 90), k);
  RlOptions o;
  o.iterations = 10;
  o.boundary = RlBoundary::Symmetric;
  o.threads = 1;
  o.row_convolution = RlRowConvolution::Direct;
  const RlResult one = richardson_lucy(g, k, o);
  EXPECT_EQ(one.engine, "rows-direct");
  o.threads = 2;
  EXPECT_EQ(max_abs_diff(richardson_lucy(g, k, o).image, one.image), 0.0);
  o.row_convolution = RlRowConvolution::Fft;
  const RlResult fft = richardson_lucy(g, k, o);
  EXPECT_EQ(fft.engine, "rows-fft");
  EXPECT_LT(max_abs_diff(fft.image, one.image), 2e-5);
}

TEST(RichardsonLucy, SeparablePathMatchesDft) {
  const cv::Mat k = cv::getGaussianKernel(7, 1.5, CV_32F) * cv::getGaussianKernel(9, 2.0, CV_32F).t();
  const cv::Mat g = blur(scene(30, 40), k);
  for (RlBoundary b : {RlBoundary::Zero, RlBoundary::Symmetric, RlBoundary::Periodic}) {
    RlOptions o;
    o.iterations = 8;
    o.boundary = b;
    o.threads = 2;
    const RlResult sep = richardson_lucy(g, k, o);
    EXPECT_EQ(sep.engine, "separable");
    o.separable = false;
    const RlResult dft = richardson_lucy(g, k, o);
    EXPECT_EQ(dft.engine, "dft");
    EXPECT_LT(max_abs_diff(sep.image, dft.image), 2e-5) << to_string(b);
  }
}

// The separable path's fused steps (ratio and update inside the column pass, the halo built in
// the interleaved rows, zero-boundary H^T as the unreversed model) against the double-precision
// oracle: an asymmetric rank-1 kernel (a flip or shift would show), an image with whole groups
// of 16 rows and column strips plus tails, every boundary, damping, weights (the scale),
// readout, acceleration.
TEST(RichardsonLucy, SeparableFusedStepsMatchTheOracleWithEveryOption) {
  const cv::Mat k = cv::Mat(row_kernel(5).t() * row_kernel(7));
  const cv::Mat g = blur(scene(37, 45, 4), k);
  cv::Mat w(g.size(), CV_32F, cv::Scalar(1.0));
  w.at<float>(20, 33) = 0;
  w.at<float>(3, 40) = 0.5f;
  for (RlBoundary b : {RlBoundary::Zero, RlBoundary::Symmetric, RlBoundary::Periodic,
                       RlBoundary::Taper})
    for (int variant = 0; variant < 4; ++variant) {
      RlOptions o;
      o.iterations = 6;
      o.boundary = b;
      o.threads = 2;
      if (variant == 1) o.damping = 0.03;
      if (variant == 2) o.readout = 0.05, o.init = RlInit::Observed;
      if (variant == 3) o.accelerate = true;
      const cv::Mat weights = variant == 0 ? w : cv::Mat();
      const RlResult r = richardson_lucy(g, k, o, weights);
      EXPECT_EQ(r.engine, "separable");
      EXPECT_LT(max_abs_diff(r.image, reference_rl(g, k, o, weights)), 2e-5)
          << to_string(b) << " variant " << variant;
    }
}

TEST(RichardsonLucy, PsfIsNormalisedWithAWarning) {
  const cv::Mat k = row_kernel(5);
  const cv::Mat g = blur(scene(10, 12), k);
  RlOptions o;
  o.iterations = 4;
  const RlResult a = richardson_lucy(g, k, o);
  const RlResult b = richardson_lucy(g, k * 3.0, o);
  ASSERT_EQ(b.warnings.size(), 1u);
  EXPECT_NE(b.warnings[0].find("normalised"), std::string::npos) << b.warnings[0];
  EXPECT_LT(max_abs_diff(a.image, b.image), 1e-6);
}

namespace {
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  } catch (const std::invalid_argument& e) {
    return std::string("std:") + e.what();
  }
  return "";
}
}  // namespace

TEST(RichardsonLucy, BadInputsAreRejectedByName) {
  const cv::Mat g = scene(10, 12);
  const cv::Mat k = row_kernel(3);
  RlOptions o;
  o.iterations = 2;
  auto run = [&](const cv::Mat& img, const cv::Mat& psf, const RlOptions& opt,
                 const cv::Mat& w = cv::Mat()) { return error_of([&] { richardson_lucy(img, psf, opt, w); }); };

  cv::Mat nan_k = k.clone();
  nan_k.at<float>(0, 1) = NAN;
  EXPECT_NE(run(g, nan_k, o).find("psf kernel(0, 1)"), std::string::npos);
  cv::Mat neg_k = k.clone();
  neg_k.at<float>(0, 2) = -0.1f;
  EXPECT_NE(run(g, neg_k, o).find("psf kernel(0, 2)"), std::string::npos);
  EXPECT_NE(run(g, cv::Mat::zeros(1, 3, CV_32F), o).find("psf sum"), std::string::npos);
  EXPECT_NE(run(g, cv::Mat(), o).find("psf kernel size"), std::string::npos);
  EXPECT_NE(run(g, row_kernel(13), o).find("psf width = 13"), std::string::npos);
  EXPECT_NE(run(g, row_kernel(11).t(), o).find("psf height = 11"), std::string::npos);
  EXPECT_NE(run(cv::Mat(), k, o).find("image size"), std::string::npos);
  cv::Mat g8;
  g.convertTo(g8, CV_8U, 255);
  EXPECT_NE(run(g8, k, o).find("image depth"), std::string::npos);
  cv::Mat g_nan = g.clone();
  g_nan.at<float>(3, 4) = INFINITY;
  EXPECT_NE(run(g_nan, k, o).find("image[3,4]"), std::string::npos);
  EXPECT_NE(run(g, k, o, cv::Mat::ones(5, 5, CV_32F)).find("weights size"), std::string::npos);
  // Weights of the wrong size are refused before any pixel is looked up through them (ASan:
  // the finiteness check read a 5 x 5 weight image at every pixel of the 12 x 10 image).
  EXPECT_NE(run(g_nan, k, o, cv::Mat::ones(5, 5, CV_32F)).find("weights size"), std::string::npos);
  cv::Mat w = cv::Mat::ones(g.size(), CV_32F);
  w.at<float>(1, 1) = -1;
  EXPECT_NE(run(g, k, o, w).find("weights[1,1]"), std::string::npos);
  EXPECT_NE(run(g, k, o, cv::Mat::zeros(g.size(), CV_32F)).find("max weight"), std::string::npos);

  RlOptions bad = o;
  bad.iterations = -1;
  EXPECT_NE(run(g, k, bad).find("iterations = -1"), std::string::npos);
  bad = o;
  bad.damping = -0.5;
  EXPECT_NE(run(g, k, bad).find("damping"), std::string::npos);
  bad = o;
  bad.readout = NAN;
  EXPECT_NE(run(g, k, bad).find("readout"), std::string::npos);
  bad = o;
  bad.init_value = 0;
  EXPECT_NE(run(g, k, bad).find("init_value"), std::string::npos);
  bad = o;
  bad.engine = RlEngine::Rows;
  EXPECT_NE(run(g, kernel_2d(3, 3), bad).find("row engine"), std::string::npos);
  EXPECT_NE(error_of([] { parse_rl_boundary("mirror"); }).find("'mirror'"), std::string::npos);
  EXPECT_EQ(parse_rl_boundary("taper"), RlBoundary::Taper);
}

TEST(RichardsonLucy, ZeroIterationsReturnTheStart) {
  RlOptions o;
  o.iterations = 0;
  const RlResult r = richardson_lucy(scene(8, 8), row_kernel(3), o);
  EXPECT_EQ(cv::norm(r.image, cv::Mat(8, 8, CV_32F, cv::Scalar(0.5)), cv::NORM_INF), 0.0);
}
