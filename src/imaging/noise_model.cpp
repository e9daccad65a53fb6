#include "erfinv_stage/imaging/noise_model.hpp"

#include <limits>
#include <random>

#include "erfinv_stage/core/enum_names.hpp"
#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {
constexpr EnumName<NoiseMode> kNoiseModes[] = {{NoiseMode::Sampled, "sampled"},
                                               {NoiseMode::AlphaSampling, "alpha"}};
}  // namespace

std::string to_string(NoiseMode mode) { return name_of(kNoiseModes, mode); }

NoiseMode noise_mode_from_string(const std::string& name) {
  return value_of(kNoiseModes, "noise_mode", name);
}

void NoiseModel::validate() const {
  require_non_negative("shot noise lambda", lambda);
  require_non_negative("read noise sigma", sigma);
  if (std::isinf(alpha)) throw InvalidArgument("noise alpha", alpha, "must be finite or NaN (drawn)");
}

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t index) {
  // SplitMix64 (Steele, Lea, Flood 2014) of the pair.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

cv::Mat apply_noise(const cv::Mat& expected, const NoiseModel& model, std::uint64_t seed) {
  model.validate();
  if (expected.empty()) throw InvalidArgument("expected image size", 0, "must not be empty");
  if (expected.type() != CV_32FC1)
    throw InvalidArgument("expected image type", expected.type(),
                          "must be CV_32FC1 (" + number(CV_32FC1) + ")");
  double lo = 0, hi = 0;
  if (!cv::checkRange(expected, true, nullptr, 0.0, std::numeric_limits<double>::max())) {
    cv::minMaxLoc(expected, &lo, &hi);
    throw InvalidArgument("expected image value", lo < 0 ? lo : hi,
                          "must be finite and >= 0 (a photo-electron intensity)");
  }
  cv::Mat out = expected.clone();
  if (model.is_noiseless()) return out;

  const double lambda = model.lambda, sigma = model.sigma;
  const bool alpha_mode = model.mode == NoiseMode::AlphaSampling;
  const bool fixed_alpha = alpha_mode && !std::isnan(model.alpha);
  cv::parallel_for_(cv::Range(0, out.rows), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      std::mt19937_64 rng(derive_seed(seed, static_cast<std::uint64_t>(r)));
      std::normal_distribution<double> normal(0.0, 1.0);
      float* row = out.ptr<float>(r);
      for (int c = 0; c < out.cols; ++c) {
        const double b = row[c];
        double v;
        if (alpha_mode) {
          const double variance = (lambda > 0 ? b / lambda : 0.0) + sigma * sigma;  // eq. 5-7
          const double alpha = fixed_alpha ? model.alpha : normal(rng);
          v = b + alpha * std::sqrt(variance);
        } else {
          v = b;
          if (lambda > 0) {
            const double mean = lambda * b;
            v = mean > 0 ? std::poisson_distribution<long long>(mean)(rng) / lambda : 0.0;
          }
          if (sigma > 0) v += sigma * normal(rng);
        }
        row[c] = static_cast<float>(v);
      }
    }
  });
  return out;
}

}  // namespace erfinv_stage
