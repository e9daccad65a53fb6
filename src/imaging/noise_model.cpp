#include "erfinv_stage/imaging/noise_model.hpp"

#include <boost/random/poisson_distribution.hpp>
#include <opencv2/core/hal/hal.hpp>

#include <algorithm>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "erfinv_stage/core/enum_names.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/imaging/camera_model.hpp"
#include "quantize_row.hpp"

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

namespace {
// The normal branch's variance correction: the (z^2 - 1) / 6 skewness term adds 1/18 and the
// rounding 1/12 to the variance, so the linear term's scale is sqrt(mean - 5/36).
constexpr double kCountVarianceCorrection = 5.0 / 36.0;

// The normal branch of poisson_count, branch-free (callers' loops vectorise it). The rounding is
// exact below 2^51 electrons.
inline double normal_count(double mean, double z) {
  const double s = std::sqrt(std::max(mean - kCountVarianceCorrection, 0.0));
  return std::max(0.0, round_to_integer(mean + s * z + (z * z - 1.0) * (1.0 / 6.0)));
}

// Where the normal branch does not hold: below its threshold, NaN, or infinite.
inline bool needs_exact_count(double mean) { return !(mean >= kPoissonNormalMinMean) || std::isinf(mean); }

constexpr int kBlockPixels = 4096;  // normals drawn per OpenCV call (amortises its set-up)

// Standard normals z1, z2 for every pixel of rows [r0, r1) (cols each): pixel (r, c) takes the
// 64 bits of derive_seed(derive_seed(seed, r), c), two 32-bit uniforms, through Box-Muller
// (OpenCV's vectorised log and polarToCart). u1 is in (0, 1]: its smallest value 2^-33 bounds
// |z| at 6.8 (probability 1e-11 beyond).
void standard_normals(std::uint64_t seed, int r0, int r1, int cols, float* z1, float* z2) {
  const int n = (r1 - r0) * cols;
  std::vector<float> radius(n), angle(n);
  for (int r = r0; r < r1; ++r) {
    const std::uint64_t row_seed = derive_seed(seed, static_cast<std::uint64_t>(r));
    float* u1 = radius.data() + (r - r0) * cols;
    float* u2 = angle.data() + (r - r0) * cols;
    for (int c = 0; c < cols; ++c) {
      const std::uint64_t h = derive_seed(row_seed, static_cast<std::uint64_t>(c));
      u1[c] = (static_cast<float>(static_cast<std::uint32_t>(h >> 32)) + 0.5f) * 0x1p-32f;
      u2[c] = static_cast<float>(static_cast<std::uint32_t>(h)) * 0x1p-32f;
    }
  }
  cv::hal::log32f(radius.data(), radius.data(), n);
  constexpr float kTwoPi = static_cast<float>(2 * M_PI);
  for (int i = 0; i < n; ++i) {
    radius[i] = std::sqrt(std::max(-2.0f * radius[i], 0.0f));  // log(1) may round above 0
    angle[i] *= kTwoPi;
  }
  cv::Mat x(1, n, CV_32F, z1), y(1, n, CV_32F, z2);
  cv::polarToCart(cv::Mat(1, n, CV_32F, radius.data()), cv::Mat(1, n, CV_32F, angle.data()), x, y);
}

// The exact counts of one row come from std::mt19937_64 seeded with this index of the row's
// stream (no pixel's: pixels use 0 .. cols - 1).
constexpr std::uint64_t kExactStreamIndex = ~0ull;
}  // namespace

double poisson_count(double mean, double z, std::mt19937_64& rng) {
  if (!(mean > 0)) return 0.0;
  if (std::isinf(mean)) return mean;
  if (mean >= kPoissonNormalMinMean) return normal_count(mean, z);
  return static_cast<double>(boost::random::poisson_distribution<long long, double>(mean)(rng));
}

cv::Mat apply_noise(const cv::Mat& expected, const NoiseModel& model, std::uint64_t seed) {
  cv::Mat out;
  apply_noise(expected, model, seed, out);
  return out;
}

namespace {
void check_expected(const cv::Mat& expected, const NoiseModel& model) {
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
}

// Noise (and, for levels > 0, quantization to `levels` steps) of a checked `expected` into
// `out`, which has its size and type (it may be `expected`).
void noise_into(const cv::Mat& expected, const NoiseModel& model, std::uint64_t seed, double levels,
                cv::Mat& out) {
  const double lambda = model.lambda, sigma = model.sigma;
  const bool alpha_mode = model.mode == NoiseMode::AlphaSampling;
  const bool fixed_alpha = alpha_mode && !std::isnan(model.alpha);
  const bool shot_normals = alpha_mode ? !fixed_alpha : lambda > 0;
  const bool read_normals = !alpha_mode && sigma > 0;
  const int cols = out.cols;
  const int block_rows = std::max(1, kBlockPixels / cols);
  const double stripes = std::max(1.0, std::ceil(double(out.rows) / block_rows));
  cv::parallel_for_(cv::Range(0, out.rows), [&](const cv::Range& rows) {
    std::vector<float> z1(shot_normals || read_normals ? block_rows * cols : 0), z2(z1.size());
    std::vector<double> v(cols);
    for (int r0 = rows.start; r0 < rows.end; r0 += block_rows) {
      const int r1 = std::min(rows.end, r0 + block_rows);
      if (!z1.empty()) standard_normals(seed, r0, r1, cols, z1.data(), z2.data());
      for (int r = r0; r < r1; ++r) {
        const float* b = expected.ptr<float>(r);
        const float* zs = z1.data() + (r - r0) * cols;
        const float* zr = z2.data() + (r - r0) * cols;
        if (alpha_mode) {
          const double shot = lambda > 0 ? 1.0 / lambda : 0.0, read = sigma * sigma;
          for (int c = 0; c < cols; ++c) {
            const double variance = b[c] * shot + read;  // eq. 5-7
            v[c] = b[c] + (fixed_alpha ? model.alpha : zs[c]) * std::sqrt(variance);
          }
        } else if (lambda > 0) {
          for (int c = 0; c < cols; ++c) v[c] = normal_count(lambda * b[c], zs[c]);
          std::optional<std::mt19937_64> rng;  // seeded only for a row that needs it (~2 us)
          for (int c = 0; c < cols; ++c) {
            const double mean = lambda * b[c];
            if (!needs_exact_count(mean)) continue;
            if (!rng) rng.emplace(derive_seed(derive_seed(seed, static_cast<std::uint64_t>(r)), kExactStreamIndex));
            v[c] = poisson_count(mean, 0.0, *rng);
          }
          for (int c = 0; c < cols; ++c) v[c] /= lambda;
        } else {
          for (int c = 0; c < cols; ++c) v[c] = b[c];
        }
        if (read_normals)
          for (int c = 0; c < cols; ++c) v[c] += sigma * zr[c];
        float* o = out.ptr<float>(r);
        for (int c = 0; c < cols; ++c) o[c] = static_cast<float>(v[c]);
        if (levels > 0) quantize_row(o, o, cols, levels);
      }
    }
  }, stripes);
}
}  // namespace

void apply_noise(const cv::Mat& expected, const NoiseModel& model, std::uint64_t seed, cv::Mat& out) {
  check_expected(expected, model);
  if (model.is_noiseless()) {
    if (out.data != expected.data) expected.copyTo(out);
    return;
  }
  out.create(expected.size(), CV_32FC1);  // reuses out's buffer when it fits
  noise_into(expected, model, seed, 0.0, out);
}

void apply_noise_quantized(const cv::Mat& expected, const NoiseModel& model, std::uint64_t seed,
                           int bit_depth, cv::Mat& out) {
  const double levels = max_digital_number(bit_depth);
  check_expected(expected, model);
  if (model.is_noiseless()) return quantize(expected, bit_depth, out);
  out.create(expected.size(), CV_32FC1);
  noise_into(expected, model, seed, levels, out);
}

}  // namespace erfinv_stage
