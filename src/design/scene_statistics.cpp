#include "erfinv_stage/design/scene_statistics.hpp"

#include <boost/math/distributions/beta.hpp>
#include <boost/math/distributions/normal.hpp>

#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {
namespace {

constexpr int kBins = 24;
constexpr int kHistogramBins = 32;
constexpr int kMinSide = 16;

// Signed frequency of DFT index k of n points, cycles/px.
double frequency(int k, int n) { return (k <= n / 2 ? k : k - n) / static_cast<double>(n); }

void check_image(const cv::Mat& im, std::size_t i) {
  const std::string name = "scene image " + std::to_string(i);
  if (im.empty()) throw InvalidArgument(name + " size", 0.0, "must not be empty");
  if (im.type() != CV_32FC1)
    throw InvalidArgument(name + " type", im.type(), "must be CV_32FC1 (grey, on [0, 1])");
  if (im.cols < kMinSide || im.rows < kMinSide)
    throw InvalidArgument(name + " side", std::min(im.cols, im.rows),
                          "must be >= " + std::to_string(kMinSide) + " px");
  double lo, hi;
  cv::minMaxLoc(im, &lo, &hi);
  if (!(lo >= 0 && hi <= 1))
    throw InvalidArgument(name + " value", lo < 0 ? lo : hi, "must be within [0, 1]");
  if (!(hi > lo)) throw InvalidArgument(name + " contrast", 0.0, "must be > 0 (a flat image)");
}

}  // namespace

SceneStatistics natural_scene_prior() {
  SceneStatistics s;
  s.exponent = 2.0;
  s.mean = 0.45;
  const double variance = 0.25 * 0.25;
  s.mean_square = variance + s.mean * s.mean;
  // Scale so that the 256 x 256 frame's band holds that variance.
  SceneStatistics unit;
  unit.amplitude = 1.0;
  unit.exponent = s.exponent;
  double total = 0;
  for (double v : row_marginal(unit, cv::Size(256, 256))) total += v;
  s.amplitude = variance * 256.0 * 256.0 / total;
  // Beta(a, b) with that mean and variance.
  const double k = s.mean * (1 - s.mean) / variance - 1;
  const boost::math::beta_distribution<double> beta(s.mean * k, (1 - s.mean) * k);
  for (int i = 0; i < kHistogramBins; ++i)
    s.histogram.push_back(boost::math::cdf(beta, double(i + 1) / kHistogramBins) -
                          boost::math::cdf(beta, double(i) / kHistogramBins));
  return s;
}

SceneStatistics fit_scene_statistics(const std::vector<cv::Mat>& images) {
  if (images.empty()) throw InvalidArgument("scene image count", 0.0, "must be >= 1");
  double sum = 0, sum_sq = 0, pixels = 0;
  std::vector<double> histogram(kHistogramBins, 0.0);
  // Bins of |f| in cycles/px shared by every image (their sizes may differ): sums of P and
  // log f and counts, pooled over the images, so the bin's P is the arithmetic mean over the
  // images as the MSE is.
  int min_side = images.front().cols;
  for (const auto& im : images) min_side = std::min({min_side, im.cols, im.rows});
  const double f_lo = 2.0 / std::max(min_side, kMinSide), f_hi = 0.5;
  const double step = std::log(f_hi / f_lo) / kBins;
  std::vector<double> p(kBins, 0), logf(kBins, 0), n(kBins, 0);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const cv::Mat& im = images[i];
    check_image(im, i);
    const double m = cv::mean(im)[0];
    sum += m * im.total();
    sum_sq += cv::sum(im.mul(im))[0];
    pixels += static_cast<double>(im.total());
    for (int r = 0; r < im.rows; ++r)
      for (int c = 0; c < im.cols; ++c)
        histogram[std::min(kHistogramBins - 1, int(im.at<float>(r, c) * kHistogramBins))] += 1;
    cv::Mat centred, spectrum;
    im.convertTo(centred, CV_64F, 1.0, -m);
    cv::dft(centred, spectrum, cv::DFT_COMPLEX_OUTPUT);
    const double norm = 1.0 / static_cast<double>(im.total());
    for (int r = 0; r < im.rows; ++r) {
      const double fy = frequency(r, im.rows);
      const cv::Vec2d* row = spectrum.ptr<cv::Vec2d>(r);
      for (int c = 0; c < im.cols; ++c) {
        const double f = std::hypot(frequency(c, im.cols), fy);
        if (f < f_lo || f > f_hi) continue;
        const int b = std::min(kBins - 1, static_cast<int>(std::log(f / f_lo) / step));
        p[b] += (row[c][0] * row[c][0] + row[c][1] * row[c][1]) * norm;
        logf[b] += std::log(f);
        n[b] += 1;
      }
    }
  }
  // log of the bin's mean P (log of a mean, not a mean of logs: one periodogram value is
  // exponentially distributed about its expectation), weighted by the frequencies it holds.
  std::vector<double> xs, ys, ws;
  for (int b = 0; b < kBins; ++b)
    if (n[b] > 0 && p[b] > 0) {
      xs.push_back(logf[b] / n[b]);
      ys.push_back(std::log(p[b] / n[b]));
      ws.push_back(n[b]);
    }
  // Weighted least squares y = a + b x.
  double w = 0, mx = 0, my = 0;
  for (std::size_t k = 0; k < xs.size(); ++k) w += ws[k], mx += ws[k] * xs[k], my += ws[k] * ys[k];
  mx /= w;
  my /= w;
  double sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < xs.size(); ++k)
    sxx += ws[k] * (xs[k] - mx) * (xs[k] - mx), sxy += ws[k] * (xs[k] - mx) * (ys[k] - my);
  if (!(sxx > 0)) throw InvalidArgument("scene frequency bins", double(xs.size()), "must be >= 2");
  const double slope = sxy / sxx;
  SceneStatistics s;
  s.exponent = -slope;
  s.amplitude = std::exp(my - slope * mx);
  s.mean = sum / pixels;
  s.mean_square = sum_sq / pixels;
  for (double& h : histogram) h /= pixels;
  s.histogram = histogram;
  s.images = static_cast<int>(images.size());
  return s;
}

std::vector<double> row_marginal(const SceneStatistics& scene, cv::Size frame) {
  if (frame.width < 2 || frame.height < 2)
    throw InvalidArgument("frame width", frame.width, "must be >= 2 px (and the height too)");
  require_finite("spectrum amplitude", scene.amplitude);
  require_finite("spectrum exponent", scene.exponent);
  std::vector<double> m(frame.width, 0.0);
  for (int k = 0; k < frame.width; ++k) {
    const double fx = frequency(k, frame.width);
    for (int j = 0; j < frame.height; ++j) {
      if (k == 0 && j == 0) continue;
      const double f2 = fx * fx + std::pow(frequency(j, frame.height), 2);
      m[k] += scene.amplitude * std::pow(f2, -scene.exponent / 2);
    }
  }
  return m;
}

double clipped_error(const SceneStatistics& scene, double variance) {
  if (!(variance > 0)) return 0.0;
  if (scene.histogram.empty()) return variance;
  const double s = std::sqrt(variance);
  const boost::math::normal_distribution<double> unit;
  const auto phi = [&](double x) { return boost::math::pdf(unit, x); };
  const auto cdf = [&](double x) { return boost::math::cdf(unit, x); };
  const int n = static_cast<int>(scene.histogram.size());
  double e = 0;
  for (int i = 0; i < n; ++i) {
    const double l = (i + 0.5) / n, a = -l / s, b = (1 - l) / s;
    // E[n^2 ; a s < n < b s] + l^2 P(n < -l) + (1 - l)^2 P(n > 1 - l).
    const double inside = variance * ((cdf(b) - cdf(a)) - (b * phi(b) - a * phi(a)));
    e += scene.histogram[i] * (inside + l * l * cdf(a) + (1 - l) * (1 - l) * (1 - cdf(b)));
  }
  return e;
}

std::string describe(const SceneStatistics& s) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "exponent %.3g, amplitude %.3g, mean %.3g (%s)", s.exponent,
                s.amplitude, s.mean,
                s.images > 0 ? (std::to_string(s.images) + " images").c_str()
                             : "natural-scene prior");
  return buf;
}

}  // namespace erfinv_stage
