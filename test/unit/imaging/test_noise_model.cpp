// Noise statistics against lambda and sigma: the sample mean within a normal confidence bound
// and the sample variance within a chi-squared one, both at a 1e-6 two-sided level, over 65536
// pixels of a flat image.
#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/imaging/camera_model.hpp"
#include "erfinv_stage/imaging/noise_model.hpp"

using namespace erfinv_stage;

namespace {

constexpr double kLevel = 1e-6;  // chance of a false failure per bound

struct Moments {
  double mean, variance;
  std::size_t n;
};

Moments moments(const cv::Mat& img) {
  cv::Scalar m, sd;
  cv::meanStdDev(img, m, sd);
  const double n = img.total();
  return {m[0], sd[0] * sd[0] * n / (n - 1), img.total()};
}

void expect_mean_and_variance(const cv::Mat& img, double mean, double variance, const char* what) {
  const Moments s = moments(img);
  const double z = boost::math::quantile(boost::math::normal(), 1 - kLevel / 2);
  EXPECT_NEAR(s.mean, mean, z * std::sqrt(variance / s.n)) << what;
  boost::math::chi_squared chi2(static_cast<double>(s.n - 1));
  const double lo = variance * boost::math::quantile(chi2, kLevel / 2) / (s.n - 1);
  const double hi = variance * boost::math::quantile(chi2, 1 - kLevel / 2) / (s.n - 1);
  EXPECT_GT(s.variance, lo) << what << ": expected variance " << variance;
  EXPECT_LT(s.variance, hi) << what << ": expected variance " << variance;
}

cv::Mat flat(double b) { return cv::Mat(256, 256, CV_32FC1, cv::Scalar(b)); }

}  // namespace

TEST(NoiseModel, ShotNoiseHasMeanBAndVarianceBOverLambda) {
  for (double lambda : {20.0, 1000.0, 20000.0}) {
    for (double b : {0.1, 0.7}) {
      NoiseModel m;
      m.lambda = lambda;
      cv::Mat out = apply_noise(flat(b), m, 7);
      expect_mean_and_variance(out, b, b / lambda, "shot");
    }
  }
}

TEST(NoiseModel, ShotNoiseIsPoissonCountsOverLambda) {
  NoiseModel m;
  m.lambda = 20;
  for (double b : {0.3, 4.0}) {  // means 6 (exact branch) and 80 (normal branch)
    cv::Mat out = apply_noise(flat(b), m, 3);
    for (auto it = out.begin<float>(); it != out.end<float>(); ++it)
      ASSERT_NEAR(*it * 20.0, std::round(*it * 20.0), 1e-4) << b;  // whole photo-electrons
  }
}

TEST(NoiseModel, ReadNoiseHasVarianceSigmaSquared) {
  NoiseModel m;
  m.sigma = 0.002;  // the paper's sigma
  expect_mean_and_variance(apply_noise(flat(0.5), m, 11), 0.5, 0.002 * 0.002, "read");
}

TEST(NoiseModel, ShotAndReadNoiseAdd) {
  NoiseModel m;
  m.lambda = 500;
  m.sigma = 0.01;
  expect_mean_and_variance(apply_noise(flat(0.4), m, 5), 0.4, 0.4 / 500 + 1e-4, "shot+read");
}

TEST(NoiseModel, AlphaSamplingMatchesEq5) {
  NoiseModel m;
  m.lambda = 500;
  m.sigma = 0.01;
  m.mode = NoiseMode::AlphaSampling;
  expect_mean_and_variance(apply_noise(flat(0.4), m, 5), 0.4, 0.4 / 500 + 1e-4, "alpha per pixel");
  // A fixed alpha: I* = B + alpha sqrt(B / lambda + sigma^2) exactly.
  m.alpha = -1.0;
  cv::Mat b = (cv::Mat_<float>(1, 3) << 0.0f, 0.25f, 1.0f);
  cv::Mat out = apply_noise(b, m, 1);
  for (int i = 0; i < 3; ++i) {
    const double bi = b.at<float>(i);
    EXPECT_NEAR(out.at<float>(i), bi - std::sqrt(bi / 500 + 1e-4), 1e-6);
  }
}

TEST(NoiseModel, LambdaZeroMeansNoShotNoise) {
  NoiseModel m;  // lambda 0, sigma 0
  cv::Mat b = flat(0.3);
  EXPECT_EQ(cv::norm(apply_noise(b, m, 1), b, cv::NORM_INF), 0.0);
  m.sigma = 0.01;  // read noise only: variance sigma^2 whatever B is
  expect_mean_and_variance(apply_noise(flat(0.9), m, 2), 0.9, 1e-4, "read only");
  m.mode = NoiseMode::AlphaSampling;
  expect_mean_and_variance(apply_noise(flat(0.9), m, 2), 0.9, 1e-4, "alpha, read only");
  // A subnormal lambda (1 / lambda overflows): no photo-electrons, and no NaN.
  NoiseModel tiny;
  tiny.lambda = 1e-310;
  const cv::Mat none = apply_noise(b, tiny, 1);
  EXPECT_TRUE(cv::checkRange(none));  // cv::norm would not see a NaN
  EXPECT_EQ(cv::countNonZero(none), 0);
}

TEST(NoiseModel, SeedsAreDeterministic) {
  NoiseModel m;
  m.lambda = 1000;
  m.sigma = 0.005;
  cv::Mat b = flat(0.5);
  cv::Mat a1 = apply_noise(b, m, 42), a2 = apply_noise(b, m, 42), c = apply_noise(b, m, 43);
  EXPECT_EQ(cv::norm(a1, a2, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a1, c, cv::NORM_INF), 0.0);
  // Rows are independent streams: no two rows alike.
  EXPECT_GT(cv::norm(a1.row(0), a1.row(1), cv::NORM_INF), 0.0);
  EXPECT_NE(derive_seed(1, 0), derive_seed(1, 1));
  EXPECT_NE(derive_seed(1, 0), derive_seed(2, 0));
}

TEST(NoiseModel, RejectsBadParametersAndImages) {
  NoiseModel m;
  m.lambda = -1;
  EXPECT_THROW(apply_noise(flat(0.5), m, 1), InvalidArgument);
  m.lambda = 100;
  m.sigma = -0.1;
  EXPECT_THROW(apply_noise(flat(0.5), m, 1), InvalidArgument);
  m.sigma = NAN;
  EXPECT_THROW(m.validate(), InvalidArgument);
  m.sigma = 0.01;
  m.alpha = INFINITY;
  EXPECT_THROW(m.validate(), InvalidArgument);
  m.alpha = NAN;
  EXPECT_THROW(apply_noise(cv::Mat(), m, 1), InvalidArgument);
  EXPECT_THROW(apply_noise(cv::Mat(4, 4, CV_8UC1, cv::Scalar(1)), m, 1), InvalidArgument);
  EXPECT_THROW(apply_noise(flat(-0.1), m, 1), InvalidArgument);
  cv::Mat nan = flat(0.5);
  nan.at<float>(3, 3) = NAN;
  EXPECT_THROW(apply_noise(nan, m, 1), InvalidArgument);
  try {
    NoiseModel bad;
    bad.lambda = -2;
    bad.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("lambda = -2"), std::string::npos) << e.what();
  }
  EXPECT_EQ(noise_mode_from_string("alpha"), NoiseMode::AlphaSampling);
  EXPECT_THROW(noise_mode_from_string("gauss"), InvalidArgument);
}

// The sampler's two branches: the exact draw below kPoissonNormalMinMean (its counts follow the
// Poisson pmf: a chi-squared goodness-of-fit at mean 5), and at or above it exactly the
// normal approximation with skewness, round(mean + sqrt(mean - 5/36) z + (z^2 - 1) / 6),
// clamped at 0, that docs/MATH.md bounds.
TEST(NoiseModel, PoissonCountIsExactBelowTheThresholdAndNormalAbove) {
  std::mt19937_64 rng(3);
  EXPECT_EQ(poisson_count(0.0, 1.0, rng), 0.0);
  EXPECT_EQ(poisson_count(-1.0, 1.0, rng), 0.0);
  EXPECT_EQ(poisson_count(NAN, 1.0, rng), 0.0);
  EXPECT_EQ(poisson_count(INFINITY, -1.0, rng), INFINITY);  // saturates, not NaN
  for (double mean : {kPoissonNormalMinMean, 2500.0, 1e6})
    for (double z : {-2.5, -0.3, 0.0, 0.7, 3.0, 6.5})
      EXPECT_EQ(poisson_count(mean, z, rng),
                std::nearbyint(mean + std::sqrt(mean - 5.0 / 36) * z + (z * z - 1) / 6))
          << mean << " " << z;
  EXPECT_EQ(poisson_count(kPoissonNormalMinMean, -8.0, rng), 0.0);  // clamped
  // Below: z is not used (the same z gives different counts) and the counts fit the pmf.
  const double mean = 5.0;
  const int n = 200000;
  std::vector<double> counts(16, 0.0);
  for (int i = 0; i < n; ++i) {
    const double c = poisson_count(mean, 0.0, rng);
    ASSERT_EQ(c, std::round(c));
    counts[std::min<std::size_t>(static_cast<std::size_t>(c), counts.size() - 1)] += 1;
  }
  double chi2 = 0, tail = 1;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    double p = std::exp(-mean + k * std::log(mean) - std::lgamma(k + 1.0));
    if (k + 1 == counts.size()) p = tail;  // the last bin holds k >= 15
    tail -= p;
    chi2 += (counts[k] - n * p) * (counts[k] - n * p) / (n * p);
  }
  boost::math::chi_squared dist(static_cast<double>(counts.size() - 1));
  EXPECT_LT(chi2, boost::math::quantile(dist, 1 - kLevel)) << "counts do not fit Poisson(5)";
}

namespace {
// Chi-squared goodness-of-fit of integer `counts` against the Poisson(mean) pmf over the bins
// holding >= 20 expected counts plus the two tails, and their mean within its normal bound,
// each at kLevel.
void expect_poisson(const std::vector<double>& counts, double mean) {
  const double n = counts.size();
  const auto pmf = [&](double k) { return std::exp(-mean + k * std::log(mean) - std::lgamma(k + 1.0)); };
  // Bins: k < lo (one tail), lo .. hi one each, k > hi (the other tail).
  int lo = static_cast<int>(mean), hi = lo;
  while (lo > 0 && n * pmf(lo - 1) >= 20) --lo;
  while (n * pmf(hi + 1) >= 20) ++hi;
  std::vector<double> observed(hi - lo + 3, 0.0), expected(hi - lo + 3, 0.0);
  for (double c : counts) observed[c < lo ? 0 : c > hi ? hi - lo + 2 : static_cast<int>(c) - lo + 1] += 1;
  double inside = 0;
  for (int k = lo; k <= hi; ++k) inside += expected[k - lo + 1] = n * pmf(k);
  double below = 0;
  for (int k = 0; k < lo; ++k) below += n * pmf(k);
  expected[0] = below;
  expected.back() = n - inside - below;
  double chi2 = 0;
  int bins = 0;
  for (std::size_t b = 0; b < observed.size(); ++b) {
    if (expected[b] < 1e-9) {
      EXPECT_EQ(observed[b], 0.0) << "mean " << mean << ": counts where the pmf has none";
      continue;
    }
    chi2 += (observed[b] - expected[b]) * (observed[b] - expected[b]) / expected[b];
    ++bins;
  }
  boost::math::chi_squared dist(bins - 1);
  EXPECT_LT(chi2, boost::math::quantile(dist, 1 - kLevel)) << "counts do not fit Poisson(" << mean << ")";
  double sum = 0;
  for (double c : counts) sum += c;
  const double z = boost::math::quantile(boost::math::normal(), 1 - kLevel / 2);
  EXPECT_NEAR(sum / n, mean, z * std::sqrt(mean / n)) << "mean " << mean;
}
}  // namespace

// The exact draws below kPoissonNormalMinMean must follow the Poisson pmf wherever a mean falls:
// below 1, small, and just under the threshold. 200000 draws per mean.
TEST(NoiseModel, ExactBranchFollowsThePoissonPmfAtEveryMean) {
  std::mt19937_64 rng(11);
  for (double mean : {0.3, 5.0, 12.5, 29.9}) {
    std::vector<double> counts(200000);
    for (double& c : counts) {
      c = poisson_count(mean, 0.0, rng);
      ASSERT_EQ(c, std::round(c));
    }
    expect_poisson(counts, mean);
  }
}

// The normal branch at and above its threshold, fed standard normals, fits the Poisson pmf just
// as well at 200000 draws (the plain rounded normal, without the skewness term, does not at
// mean 30: its CDF is off by 0.012 there).
TEST(NoiseModel, NormalBranchFollowsThePoissonPmfFromTheThreshold) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  for (double mean : {kPoissonNormalMinMean, 45.3, 612.4, 2000.0}) {
    std::vector<double> counts(200000);
    for (double& c : counts) {
      c = poisson_count(mean, normal(rng), rng);
      ASSERT_EQ(c, std::round(c));
    }
    expect_poisson(counts, mean);
  }
}

// Through apply_noise on flat images across the branch boundary (means 29 and 31, and above):
// the mean B, the variance B / lambda, and the Poisson skewness 1 / sqrt(lambda B) of the
// counts (its sample standard error sqrt(6 / n)), at kLevel.
TEST(NoiseModel, ShotNoiseMomentsAcrossTheApproximationBoundary) {
  const double z = boost::math::quantile(boost::math::normal(), 1 - kLevel / 2);
  for (double mean : {kPoissonNormalMinMean - 1, kPoissonNormalMinMean + 1, 100.0, 1500.0}) {
    NoiseModel m;
    m.lambda = 2000;  // the stream's
    const double b = mean / m.lambda;
    const cv::Mat out = apply_noise(flat(b), m, 9);
    expect_mean_and_variance(out, b, b / m.lambda, "shot across the boundary");
    double m3 = 0, m2 = 0;
    for (auto it = out.begin<float>(); it != out.end<float>(); ++it) {
      const double d = *it - b;
      m2 += d * d, m3 += d * d * d;
    }
    const double n = out.total(), skew = (m3 / n) / std::pow(m2 / n, 1.5);
    EXPECT_NEAR(skew, 1 / std::sqrt(mean), z * std::sqrt(6 / n)) << "skewness at mean " << mean;
  }
}

// Counter-based: pixel (row, col)'s noise depends only on (seed, row, col), not on the image's
// height, the thread count or the row blocks the normals are drawn in.
TEST(NoiseModel, NoiseOfAPixelDependsOnlyOnSeedRowAndColumn) {
  NoiseModel m;
  m.lambda = 2000;
  m.sigma = 0.004;
  cv::Mat b(300, 80, CV_32FC1);
  cv::randu(b, 0.0, 1.0);  // both branches
  const cv::Mat whole = apply_noise(b, m, 21);
  EXPECT_EQ(cv::norm(apply_noise(b.rowRange(0, 7), m, 21), whole.rowRange(0, 7), cv::NORM_INF), 0.0);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const cv::Mat one = apply_noise(b, m, 21);
  cv::setNumThreads(threads);
  EXPECT_EQ(cv::norm(one, whole, cv::NORM_INF), 0.0);
}

// The normals behind both noises: the read noise (z2) and eq. 5's alpha (z1) of one seed are
// standard normal (Kolmogorov-Smirnov), uncorrelated with each other and with their neighbours
// along rows and columns, each at kLevel.
TEST(NoiseModel, NormalsAreIndependentStandardNormals) {
  NoiseModel read;  // out = 0 + 1 * z2
  read.sigma = 1.0;
  NoiseModel alpha = read;  // out = 0 + z1 sqrt(0 + 1)
  alpha.mode = NoiseMode::AlphaSampling;
  const cv::Mat z2 = apply_noise(flat(0.0), read, 17), z1 = apply_noise(flat(0.0), alpha, 17);
  const double n = z1.total();
  const double ks_bound = std::sqrt(-std::log(kLevel / 2) / (2 * n));
  for (const cv::Mat* z : {&z1, &z2}) {
    std::vector<float> v(z->begin<float>(), z->end<float>());
    std::sort(v.begin(), v.end());
    double d = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const double f = boost::math::cdf(boost::math::normal(), v[i]);
      d = std::max({d, f - i / n, (i + 1) / n - f});
    }
    EXPECT_LT(d, ks_bound) << (z == &z1 ? "z1" : "z2") << " is not N(0, 1)";
  }
  const double corr_bound = boost::math::quantile(boost::math::normal(), 1 - kLevel / 2) / std::sqrt(n);
  const auto corr = [](const cv::Mat& a, const cv::Mat& b) {
    return a.dot(b) / std::sqrt(a.dot(a) * b.dot(b));  // both of mean 0
  };
  EXPECT_LT(std::abs(corr(z1, z2)), corr_bound) << "z1 and z2";
  EXPECT_LT(std::abs(corr(z1.colRange(0, 255), z1.colRange(1, 256))), 1.01 * corr_bound) << "along rows";
  EXPECT_LT(std::abs(corr(z1.rowRange(0, 255), z1.rowRange(1, 256))), 1.01 * corr_bound) << "along columns";
}

// The exact counts (a mean below kPoissonNormalMinMean: each pixel's own counter-based engine)
// are uncorrelated with their neighbours along rows and columns, and between two seeds, at kLevel.
TEST(NoiseModel, ExactCountsOfNeighbouringPixelsAreIndependent) {
  NoiseModel m;
  m.lambda = 5.0;  // mean 5 electrons at B = 1: every pixel exact
  const cv::Mat a = apply_noise(flat(1.0), m, 23) - 1.0, b = apply_noise(flat(1.0), m, 24) - 1.0;
  const double n = a.total();
  const double corr_bound = boost::math::quantile(boost::math::normal(), 1 - kLevel / 2) / std::sqrt(n);
  const auto corr = [](const cv::Mat& x, const cv::Mat& y) {
    return x.dot(y) / std::sqrt(x.dot(x) * y.dot(y));  // both of mean ~0
  };
  EXPECT_NEAR(cv::mean(a)[0], 0.0, 6 * std::sqrt(1.0 / 5 / n));
  EXPECT_LT(std::abs(corr(a, b)), 1.01 * corr_bound) << "two seeds";
  EXPECT_LT(std::abs(corr(a.colRange(0, 255), a.colRange(1, 256))), 1.01 * corr_bound) << "along rows";
  EXPECT_LT(std::abs(corr(a.rowRange(0, 255), a.rowRange(1, 256))), 1.01 * corr_bound) << "along columns";
}

// One pass of noise and quantization gives the bits of the two passes, in place or not, on
// the pool or on the calling thread alone (the stream worker's).
TEST(NoiseModel, NoiseQuantizedInOnePassIsQuantizeOfNoise) {
  cv::Mat b(300, 90, CV_32FC1);  // rows beyond one block of normals
  cv::randu(b, 0.0, 1.05);  // saturating pixels too
  for (NoiseMode mode : {NoiseMode::Sampled, NoiseMode::AlphaSampling})
    for (int bits : {8, 12, 16}) {
      NoiseModel m;
      m.lambda = 2000;
      m.sigma = 0.004;
      m.mode = mode;
      const cv::Mat expected = quantize(apply_noise(b, m, 4), bits);
      cv::Mat out;
      apply_noise_quantized(b, m, 4, bits, out);
      EXPECT_EQ(cv::norm(out, expected, cv::NORM_INF), 0.0) << bits;
      cv::Mat in_place = b.clone();
      apply_noise_quantized(in_place, m, 4, bits, in_place);
      EXPECT_EQ(cv::norm(in_place, expected, cv::NORM_INF), 0.0) << bits;
      cv::Mat serial;
      apply_noise_quantized(b, m, 4, bits, serial, false);
      EXPECT_EQ(cv::norm(serial, expected, cv::NORM_INF), 0.0) << bits << ", on this thread";
    }
  NoiseModel none;
  cv::Mat out;
  apply_noise_quantized(b, none, 4, 8, out);
  EXPECT_EQ(cv::norm(out, quantize(b, 8), cv::NORM_INF), 0.0);
  EXPECT_THROW(apply_noise_quantized(b, none, 4, 10, out), InvalidArgument);
  NoiseModel bad;
  bad.lambda = -1;
  EXPECT_THROW(apply_noise_quantized(b, bad, 4, 8, out), InvalidArgument);
}

// Noise into a reused buffer (the frame stream's path, in place) is the same draw as into a new one.
TEST(NoiseModel, InPlaceIntoAReusedBufferIsTheSameDraw) {
  NoiseModel m;
  m.lambda = 2000;
  m.sigma = 0.004;
  cv::Mat b(64, 80, CV_32FC1);
  cv::randu(b, 0.05, 0.95);  // both branches: means 100 .. 1900
  cv::Mat buffer(64, 80, CV_32FC1, cv::Scalar(7));
  for (std::uint64_t seed : {1, 2}) {
    b.copyTo(buffer);
    apply_noise(buffer, m, seed, buffer);
    EXPECT_EQ(cv::norm(buffer, apply_noise(b, m, seed), cv::NORM_INF), 0.0) << seed;
  }
}
