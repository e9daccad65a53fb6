#include "erfinv_stage/imaging/noise_model.hpp"

#include <boost/random/poisson_distribution.hpp>

#include <algorithm>
#include <limits>
#include <optional>
#include <random>
#include <vector>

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

namespace {
// poisson_count without the exact branch: 0, or the normal approximation at or above
// kPoissonNormalMinMean. False when the mean needs the exact draw.
bool approximate_count(double mean, double z, double* count) {
  if (!(mean > 0)) return *count = 0.0, true;
  if (mean >= kPoissonNormalMinMean) return *count = std::max(0.0, std::nearbyint(mean + std::sqrt(mean) * z)), true;
  return false;
}
}  // namespace

double poisson_count(double mean, double z, std::mt19937_64& rng) {
  double count;
  if (approximate_count(mean, z, &count)) return count;
  return static_cast<double>(boost::random::poisson_distribution<long long, double>(mean)(rng));
}

cv::Mat apply_noise(const cv::Mat& expected, const NoiseModel& model, std::uint64_t seed) {
  cv::Mat out;
  apply_noise(expected, model, seed, out);
  return out;
}

void apply_noise(const cv::Mat& expected, const NoiseModel& model, std::uint64_t seed, cv::Mat& out) {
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
  if (out.data != expected.data) expected.copyTo(out);  // reuses out's buffer when it fits
  if (model.is_noiseless()) return;

  const double lambda = model.lambda, sigma = model.sigma;
  const bool alpha_mode = model.mode == NoiseMode::AlphaSampling;
  const bool fixed_alpha = alpha_mode && !std::isnan(model.alpha);
  // Per row: standard normals in bulk from cv::RNG (its vectorised fill is ~5 ns a value,
  // std::normal_distribution ~30), and std::mt19937_64 for the exact Poisson draws (Boost's
  // PTRS sampler: ~50 ns a draw against ~230 for std::poisson_distribution, whose set-up per
  // mean dominates when every pixel has its own mean), seeded only for a row that needs one
  // (its 2.5 KB state costs ~2 us to seed).
  const bool shot_normals = alpha_mode ? !fixed_alpha : lambda > 0;
  const bool read_normals = !alpha_mode && sigma > 0;
  cv::parallel_for_(cv::Range(0, out.rows), [&](const cv::Range& rows) {
    std::vector<float> z1(shot_normals ? out.cols : 0), z2(read_normals ? out.cols : 0);
    std::optional<std::mt19937_64> rng;
    for (int r = rows.start; r < rows.end; ++r) {
      const std::uint64_t row_seed = derive_seed(seed, static_cast<std::uint64_t>(r));
      cv::RNG normals(row_seed);
      if (shot_normals) normals.fill(cv::Mat(1, out.cols, CV_32F, z1.data()), cv::RNG::NORMAL, 0, 1);
      if (read_normals) normals.fill(cv::Mat(1, out.cols, CV_32F, z2.data()), cv::RNG::NORMAL, 0, 1);
      rng.reset();
      float* row = out.ptr<float>(r);
      for (int c = 0; c < out.cols; ++c) {
        const double b = row[c];
        double v;
        if (alpha_mode) {
          const double variance = (lambda > 0 ? b / lambda : 0.0) + sigma * sigma;  // eq. 5-7
          const double alpha = fixed_alpha ? model.alpha : z1[c];
          v = b + alpha * std::sqrt(variance);
        } else {
          v = b;
          if (lambda > 0) {
            double count;
            if (!approximate_count(lambda * b, z1[c], &count)) {
              if (!rng) rng.emplace(derive_seed(row_seed, 1));
              count = poisson_count(lambda * b, z1[c], *rng);
            }
            v = count / lambda;
          }
          if (sigma > 0) v += sigma * z2[c];
        }
        row[c] = static_cast<float>(v);
      }
    }
  });
}

}  // namespace erfinv_stage
