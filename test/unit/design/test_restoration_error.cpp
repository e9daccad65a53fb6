// The restoration-error model: the scene statistics (prior, fit, clipping) and the predictor
// (the linearised-RL formula against a Monte Carlo Landweber run, limits, ordering, bad input).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <random>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/design/restoration_error.hpp"
#include "erfinv_stage/design/scene_statistics.hpp"

using namespace erfinv_stage;

namespace {

double frequency(int k, int n) { return (k <= n / 2 ? k : k - n) / double(n); }

// A Gaussian random field on n x n with the periodogram expectation amplitude |f|^-exponent
// (random phases), mean 0: the DFT coefficients have variance P (W H).
cv::Mat random_field(int n, double amplitude, double exponent, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  cv::Mat spec(n, n, CV_64FC2);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double f2 = std::pow(frequency(c, n), 2) + std::pow(frequency(r, n), 2);
      const double sd = f2 > 0 ? std::sqrt(amplitude * std::pow(f2, -exponent / 2) * n * n / 2) : 0;
      spec.at<cv::Vec2d>(r, c) = {sd * g(rng), sd * g(rng)};
    }
  cv::Mat field;
  cv::dft(spec, field, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
  return field;  // real part of a complex Gaussian field: half the variance per part, times 2
}

cv::Mat kernel_of(const std::string& name, double v_e = 50, double gamma = 3) {
  ProfileSpec s;
  s.name = name;
  s.gamma = gamma;
  s.entry_speed = v_e;
  return psf_from_profile(*make_profile(s), 8.0).kernel;
}

RestorationModel unclipped(double sigma, cv::Size frame = cv::Size(256, 256)) {
  RestorationModel m;
  m.scene.histogram.clear();  // no clipping: the linear model alone
  m.sigma = sigma;
  m.frame = frame;
  return m;
}

}  // namespace

TEST(SceneStatistics, PriorHoldsItsVarianceAndHistogram) {
  const SceneStatistics s = natural_scene_prior();
  EXPECT_EQ(s.exponent, 2.0);
  double total = 0;
  for (double v : row_marginal(s, cv::Size(256, 256))) total += v;
  EXPECT_NEAR(total / (256.0 * 256.0), 0.0625, 1e-12);
  double sum = 0, mean = 0;
  for (std::size_t i = 0; i < s.histogram.size(); ++i) {
    sum += s.histogram[i];
    mean += s.histogram[i] * (i + 0.5) / s.histogram.size();
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(mean, 0.45, 2e-3);
  EXPECT_NEAR(s.mean_square - s.mean * s.mean, 0.0625, 1e-12);
}

TEST(SceneStatistics, FitRecoversAPowerLaw) {
  std::mt19937 rng(3);
  // Amplitudes that keep the fields well inside [0, 1] (std about 0.05 to 0.1, no clipping).
  for (auto [exponent, amplitude] : {std::pair{2.0, 1e-4}, {2.6, 2e-5}, {3.2, 3e-6}}) {
    std::vector<cv::Mat> images;
    for (int k = 0; k < 6; ++k) {
      cv::Mat f = random_field(128, amplitude, exponent, rng), im;
      f.convertTo(im, CV_32F, 1.0, 0.5);
      cv::min(cv::max(im, 0.0), 1.0, im);
      images.push_back(im);
    }
    const SceneStatistics s = fit_scene_statistics(images);
    EXPECT_NEAR(s.exponent, exponent, 0.05) << describe(s);
    EXPECT_NEAR(std::log(s.amplitude), std::log(amplitude), 0.15) << describe(s);
    EXPECT_NEAR(s.mean, 0.5, 0.02);
    EXPECT_EQ(s.images, 6);
  }
}

TEST(SceneStatistics, ClippedErrorBetweenHalfAndAll) {
  SceneStatistics s;
  EXPECT_DOUBLE_EQ(clipped_error(s, 0.01), 0.01);  // no histogram: nothing clipped
  s.histogram.assign(32, 0.0);
  s.histogram[15] = 1;  // all mid-grey: almost nothing clipped at small errors
  EXPECT_NEAR(clipped_error(s, 1e-4), 1e-4, 1e-9);
  s.histogram.assign(32, 0.0);
  s.histogram[0] = 1;  // all black (bin centre 1/64): about half of a large error is cut
  EXPECT_NEAR(clipped_error(s, 0.04) / 0.04, 0.5, 0.1);
  EXPECT_LT(clipped_error(s, 0.04), 0.04);
  EXPECT_EQ(clipped_error(s, 0.0), 0.0);
}

TEST(SceneStatistics, BadImages) {
  EXPECT_THROW(fit_scene_statistics({}), InvalidArgument);
  EXPECT_THROW(fit_scene_statistics({cv::Mat()}), InvalidArgument);
  EXPECT_THROW(fit_scene_statistics({cv::Mat(32, 32, CV_8U, cv::Scalar(3))}), InvalidArgument);
  EXPECT_THROW(fit_scene_statistics({cv::Mat(8, 8, CV_32F, cv::Scalar(0.3))}), InvalidArgument);
  EXPECT_THROW(fit_scene_statistics({cv::Mat(32, 32, CV_32F, cv::Scalar(0.3))}), InvalidArgument);
  cv::Mat bright(32, 32, CV_32F, cv::Scalar(0.5));
  bright.at<float>(3, 3) = 1.5f;
  EXPECT_THROW(fit_scene_statistics({bright}), InvalidArgument);
}

// The formula against the iteration it linearises: Landweber x <- x + K^T (b - K x), periodic,
// on Gaussian fields of the model's spectrum with white noise, averaged over fields.
TEST(RestorationError, MatchesAMonteCarloLandweberRun) {
  const int n = 64, iterations = 30;
  const double amplitude = 2e-4, exponent = 2.4, sigma = 0.01;
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const char* name : {"linear", "erfinv", "dwell"}) {
    SCOPED_TRACE(name);
    const cv::Mat psf = kernel_of(name, 50, 1.0);  // 17 px at 8 px/mm
    // The kernel on the periodic grid, and its transfer function.
    cv::Mat kpad = cv::Mat::zeros(n, n, CV_64F);
    const int c0 = (psf.cols - 1) / 2;
    for (int c = 0; c < psf.cols; ++c) kpad.at<double>(0, ((c - c0) % n + n) % n) = psf.at<float>(0, c);
    cv::Mat K;
    cv::dft(kpad, K, cv::DFT_COMPLEX_OUTPUT);
    double mse = 0;
    const int fields = 40;
    for (int k = 0; k < fields; ++k) {
      const cv::Mat truth = random_field(n, amplitude, exponent, rng);
      cv::Mat T, B;
      cv::dft(truth, T, cv::DFT_COMPLEX_OUTPUT);
      cv::mulSpectrums(T, K, B, 0);
      cv::Mat b;
      cv::dft(B, b, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) b.at<double>(r, c) += sigma * g(rng);
      cv::Mat x = cv::Mat::zeros(n, n, CV_64F);  // the flat start (mean 0)
      for (int it = 0; it < iterations; ++it) {
        cv::Mat X, KX, kx, res, R, KtR, ktr;
        cv::dft(x, X, cv::DFT_COMPLEX_OUTPUT);
        cv::mulSpectrums(X, K, KX, 0);
        cv::dft(KX, kx, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
        res = b - kx;
        cv::dft(res, R, cv::DFT_COMPLEX_OUTPUT);
        cv::mulSpectrums(R, K, KtR, 0, true);  // K^T: the conjugate
        cv::dft(KtR, ktr, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
        x += ktr;
      }
      cv::Mat d = x - truth;
      mse += d.dot(d) / (n * n);
    }
    mse /= fields;
    RestorationModel m = unclipped(sigma, cv::Size(n, n));
    m.scene.amplitude = amplitude;
    m.scene.exponent = exponent;
    m.scene.mean = 0.5;
    m.scene.mean_square = 0.3;
    const ErrorPrediction p = RestorationErrorPredictor(m).predict(psf);
    EXPECT_NEAR(p.spectral / mse, 1.0, 0.08) << "predicted " << p.spectral << " measured " << mse;
    EXPECT_EQ(p.border, 0.0);  // symmetric
  }
}

TEST(RestorationError, DiracKeepsOnlyTheNoise) {
  cv::Mat dirac = cv::Mat::zeros(1, 1, CV_32F);
  dirac.at<float>(0, 0) = 1;
  for (double sigma : {0.0, 0.003, 0.02}) {
    const ErrorPrediction p = RestorationErrorPredictor(unclipped(sigma)).predict(dirac);
    EXPECT_NEAR(p.mse, sigma * sigma, 1e-15);
  }
  RestorationModel m = unclipped(0.01);
  m.lambda = 500;  // eq. 5: V = B / lambda, averaged: mean / lambda
  EXPECT_NEAR(RestorationErrorPredictor(m).predict(dirac).mse,
              1e-4 + m.scene.mean / 500, 1e-15);
}

// The amplified noise is clipped with the restored image: a dark scene loses about half of it.
TEST(RestorationError, ClipsTheNoiseOverTheScenesHistogram) {
  cv::Mat dirac = cv::Mat::ones(1, 1, CV_32F);
  RestorationModel m = unclipped(0.1);
  m.scene.histogram.assign(32, 0.0);
  m.scene.histogram[0] = 1;  // every pixel near black
  const double clipped = RestorationErrorPredictor(m).predict(dirac).mse;
  EXPECT_NEAR(clipped, clipped_error(m.scene, 0.01), 1e-15);
  EXPECT_LT(clipped, 0.6 * 0.01);
  EXPECT_GT(clipped, 0.4 * 0.01);
}

TEST(RestorationError, OrdersBlurNoiseAndIterations) {
  const RestorationErrorPredictor low(unclipped(0.002)), high(unclipped(0.05));
  const cv::Mat lin3 = kernel_of("linear", 50, 3), lin5 = kernel_of("linear", 50, 5);
  const cv::Mat dwell = kernel_of("dwell"), erf = kernel_of("erfinv");
  EXPECT_LT(low.predict(lin3).mse, low.predict(lin5).mse);  // a longer blur loses more
  EXPECT_LT(low.predict(lin3).mse, high.predict(lin3).mse);  // more noise
  EXPECT_LT(low.predict(dwell).mse, low.predict(erf).mse);   // a sharp core restores better
  RestorationModel more = unclipped(0.002);
  more.iterations = 200;  // noise-free-ish: more iterations recover more detail
  EXPECT_LT(RestorationErrorPredictor(more).predict(erf).mse, low.predict(erf).mse);
  // Wiener is the best linear filter for this spectrum and noise: never above the RL model.
  for (double sigma : {0.002, 0.02}) {
    RestorationModel w = unclipped(sigma);
    w.predictor = ErrorPredictor::Wiener;
    for (const cv::Mat& k : {lin3, dwell, erf})
      EXPECT_LE(RestorationErrorPredictor(w).predict(k).spectral,
                RestorationErrorPredictor(unclipped(sigma)).predict(k).spectral * (1 + 1e-9));
  }
}

TEST(RestorationError, ZeroPaddingAddsABorderTerm) {
  RestorationModel zero = unclipped(0.002);
  zero.boundary = RlBoundary::Zero;
  const RestorationErrorPredictor z(zero), s(unclipped(0.002));
  const cv::Mat lin = kernel_of("linear"), dwell = kernel_of("dwell");
  EXPECT_GT(z.predict(lin).border, 1e-3);
  EXPECT_GT(z.predict(lin).border, 10 * z.predict(dwell).border);  // a wide PSF reaches further
  EXPECT_EQ(s.predict(lin).border, 0.0);
  EXPECT_DOUBLE_EQ(z.predict(lin).spectral, s.predict(lin).spectral);
  EXPECT_DOUBLE_EQ(z.predict(lin).mse, z.predict(lin).spectral + z.predict(lin).border);
  // The interior (a kernel half-length dropped) keeps part of the border error, less of it.
  const ErrorPrediction in = z.predict(lin, 24);
  EXPECT_GT(in.interior, in.spectral);
  EXPECT_LT(in.interior, in.mse);
  EXPECT_DOUBLE_EQ(s.predict(lin, 24).interior, s.predict(lin).spectral);
  EXPECT_THROW(z.predict(lin, 128), InvalidArgument);
}

TEST(RestorationError, BadInput) {
  const RestorationErrorPredictor p(RestorationModel{});
  EXPECT_THROW(p.predict(cv::Mat()), InvalidArgument);
  EXPECT_THROW(p.predict(cv::Mat(3, 3, CV_32F, cv::Scalar(1.0 / 9))), InvalidArgument);  // 2-D
  EXPECT_THROW(p.predict(cv::Mat(1, 2, CV_32F, cv::Scalar(0.5))), InvalidArgument);      // even
  EXPECT_THROW(p.predict(cv::Mat(1, 3, CV_32F, cv::Scalar(0.5))), InvalidArgument);      // sum 1.5
  EXPECT_THROW(p.predict(cv::Mat(1, 301, CV_32F, cv::Scalar(1.0 / 301))), InvalidArgument);  // > frame
  RestorationModel m;
  m.sigma = -1;
  EXPECT_THROW(RestorationErrorPredictor{m}, InvalidArgument);
  m = RestorationModel{};
  m.iterations = 0;
  EXPECT_THROW(RestorationErrorPredictor{m}, InvalidArgument);
  m = RestorationModel{};
  m.scene.amplitude = NAN;
  EXPECT_THROW(RestorationErrorPredictor{m}, InvalidArgument);
  m = RestorationModel{};
  m.frame = cv::Size(8, 8);
  EXPECT_THROW(RestorationErrorPredictor{m}, InvalidArgument);
  EXPECT_THROW(parse_error_predictor("magic"), InvalidArgument);
  EXPECT_EQ(parse_error_predictor("wiener"), ErrorPredictor::Wiener);
}
