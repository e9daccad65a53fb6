#include "erfinv_stage/design/restoration_error.hpp"

#include <opencv2/core.hpp>

#include <cmath>

#include "erfinv_stage/core/enum_names.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/deconvolution/richardson_lucy.hpp"

namespace erfinv_stage {
namespace {

// |K(k / W)|^2 for k = 0 .. W-1: the kernel laid circularly (tap o at index o mod W) and DFT'd.
std::vector<double> transfer_power(const cv::Mat& psf, int width) {
  cv::Mat row = cv::Mat::zeros(1, width, CV_64F);
  const int centre = (psf.cols - 1) / 2;
  for (int c = 0; c < psf.cols; ++c) {
    const int o = c - centre;
    row.at<double>(0, ((o % width) + width) % width) += psf.at<double>(0, c);
  }
  cv::Mat spectrum;
  cv::dft(row, spectrum, cv::DFT_COMPLEX_OUTPUT);
  std::vector<double> k2(width);
  for (int k = 0; k < width; ++k) {
    const cv::Vec2d z = spectrum.at<cv::Vec2d>(0, k);
    k2[k] = std::min(1.0, z[0] * z[0] + z[1] * z[1]);
  }
  return k2;
}

// (1 - (1 - x)^k)^2 / x without cancellation for small x (-> k^2 x).
double amplified_noise(double x, int k) {
  if (x < 1e-10) return static_cast<double>(k) * k * x;
  const double one_minus_q = -std::expm1(k * std::log1p(-std::min(x, 1.0 - 1e-16)));
  return one_minus_q * one_minus_q / x;
}

constexpr EnumName<ErrorPredictor> kPredictors[] = {{ErrorPredictor::RichardsonLucy, "rl"},
                                                     {ErrorPredictor::Wiener, "wiener"}};

}  // namespace

std::string to_string(ErrorPredictor p) { return name_of(kPredictors, p); }

ErrorPredictor parse_error_predictor(const std::string& name) {
  return value_of(kPredictors, "predictor", name);
}

void validate(const RestorationModel& m) {
  require_positive("spectrum amplitude", m.scene.amplitude);
  require_finite("spectrum exponent", m.scene.exponent);
  require_in_range("spectrum mean", m.scene.mean, 1e-6, 1.0);
  require_in_range("spectrum mean_square", m.scene.mean_square,
                   m.scene.mean * m.scene.mean, 1.0);
  require_non_negative("lambda", m.lambda);
  require_non_negative("sigma", m.sigma);
  require_at_least("frame width", m.frame.width, 16);
  require_at_least("frame height", m.frame.height, 16);
  require_at_most("frame width", m.frame.width, 1 << 16);
  require_at_most("frame height", m.frame.height, 1 << 16);
  require_in_range("iterations", m.iterations, 1, 100000);
}

RestorationErrorPredictor::RestorationErrorPredictor(RestorationModel model)
    : model_(std::move(model)) {
  validate(model_);
  noise_variance_ = model_.sigma * model_.sigma +
                    (model_.lambda > 0 ? model_.scene.mean / model_.lambda : 0.0);
  marginal_ = row_marginal(model_.scene, model_.frame);
  if (model_.predictor == ErrorPredictor::Wiener) {
    // P on the whole grid (the Wiener error is not linear in P, so no marginal).
    const int w = model_.frame.width, h = model_.frame.height;
    spectrum_2d_.create(h, w, CV_64F);
    for (int j = 0; j < h; ++j)
      for (int k = 0; k < w; ++k) {
        const double fx = (k <= w / 2 ? k : k - w) / double(w);
        const double fy = (j <= h / 2 ? j : j - h) / double(h);
        const double f2 = fx * fx + fy * fy;
        spectrum_2d_.at<double>(j, k) =
            f2 > 0 ? model_.scene.amplitude * std::pow(f2, -model_.scene.exponent / 2) : 0;
      }
  }
}

ErrorPrediction RestorationErrorPredictor::predict(const cv::Mat& psf_in, int interior_border) const {
  validate_psf(psf_in);
  if (psf_in.rows != 1 || psf_in.cols % 2 == 0)
    throw InvalidArgument("psf rows", psf_in.rows,
                          "the predictor needs a 1 x N kernel, N odd (motion along the rows); "
                          "got " + std::to_string(psf_in.rows) + " x " +
                              std::to_string(psf_in.cols));
  const int w = model_.frame.width, h = model_.frame.height;
  require_in_range("interior border", interior_border, 0, (w - 1) / 2);
  if (psf_in.cols > w)
    throw InvalidArgument("psf width", psf_in.cols,
                          "must not exceed the frame width " + std::to_string(w) + " px", w);
  cv::Mat psf;
  psf_in.convertTo(psf, CV_64F);
  const std::vector<double> k2 = transfer_power(psf, w);
  const double s2 = noise_variance_, pixels = double(w) * h;
  const int it = model_.iterations;

  ErrorPrediction e;
  double total = 0;
  if (model_.predictor == ErrorPredictor::RichardsonLucy) {
    double noise = 0;
    for (int k = 0; k < w; ++k) {
      const double q = std::pow(1.0 - k2[k], it);
      total += q * q * marginal_[k];
      noise += s2 * h * amplified_noise(k2[k], it);
    }
    // The amplified noise, as a per-pixel variance, after the restored image's clip to [0, 1].
    total += clipped_error(model_.scene, noise / pixels) * pixels;
  } else {
    for (int j = 0; j < h; ++j)
      for (int k = 0; k < w; ++k) {
        const double p = spectrum_2d_.at<double>(j, k);
        const double d = k2[k] * p + s2;
        total += d > 0 ? p * s2 / d : 0.0;  // zeros of K with no noise: lost detail (p)
        if (d == 0) total += p;
      }
  }
  e.spectral = total / pixels;

  double interior_border_term = 0;
  if (model_.boundary != RlBoundary::Symmetric) {
    const double mean = model_.scene.mean;
    cv::Mat flat(1, w, CV_32F, cv::Scalar(mean));
    RlOptions rl;
    rl.iterations = it;
    rl.boundary = model_.boundary;
    rl.threads = 0;  // OpenCV's count is left alone (callers may run predictors in parallel)
    cv::Mat restored = richardson_lucy(flat, psf, rl).image;
    cv::min(cv::max(restored, 0.0), 1.0, restored);
    cv::Mat diff;
    cv::subtract(restored, flat, diff, cv::noArray(), CV_64F);
    diff = diff.mul(diff);
    const double scale = model_.scene.mean_square / (mean * mean);
    e.border = cv::sum(diff)[0] / w * scale;
    const cv::Mat inner = diff.colRange(interior_border, w - interior_border);
    interior_border_term = cv::sum(inner)[0] / inner.cols * scale;
  }
  e.mse = e.spectral + e.border;
  e.interior = e.spectral + interior_border_term;
  return e;
}

}  // namespace erfinv_stage
