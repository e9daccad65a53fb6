#include "erfinv_stage/imaging/noise_model.hpp"

#include <boost/random/poisson_distribution.hpp>
#include <opencv2/core/hal/hal.hpp>

#include <algorithm>
#include <limits>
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

constexpr int kBlockPixels = 4096;  // normals drawn per log32f call (amortises its set-up)

// The row loops below are compiled for AVX-512 and AVX2 as well (picked at load time) and, with
// -ffp-contract=off on this file (CMakeLists.txt), give the same bits in every clone.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define ERFINV_ROW_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define ERFINV_ROW_CLONES
#endif

// Pixel c's Box-Muller inputs from the 64 bits of derive_seed(row_seed, c): the high 32 give
// u1 in (0, 1] (its smallest value 2^-33 bounds |z| at 6.8, probability 1e-11 beyond), the low
// 32 a uniform angle phi = q pi/2 + theta, the quadrant q from the top 2 bits and
// theta in [-pi/4, pi/4) from the other 30; (cos phi, sin phi) come from Cephes' single-
// precision polynomials for sin and cos on [-pi/4, pi/4] (about 1 ulp; OpenCV's polarToCart
// cost 3.6 ns a value here, these a fraction of that).
ERFINV_ROW_CLONES void box_muller_inputs(std::uint64_t row_seed, int cols, float* u1, float* cos_phi,
                                    float* sin_phi) {
  for (int c = 0; c < cols; ++c) {
    const std::uint64_t h = derive_seed(row_seed, static_cast<std::uint64_t>(c));
    u1[c] = (static_cast<float>(static_cast<std::uint32_t>(h >> 32)) + 0.5f) * 0x1p-32f;
    const auto low = static_cast<std::uint32_t>(h);
    const std::uint32_t q = low >> 30;
    // (A signed conversion: it vectorises, the unsigned one does not before AVX-512.)
    const float theta = (static_cast<float>(static_cast<std::int32_t>(low & 0x3FFFFFFFu)) * 0x1p-30f - 0.5f) *
                        static_cast<float>(M_PI / 2);
    const float t2 = theta * theta;
    const float sn = theta + theta * t2 * (-1.6666654611e-1f + t2 * (8.3321608736e-3f + t2 * -1.9515295891e-4f));
    const float cs = 1.0f - 0.5f * t2 + t2 * t2 * (4.166664568298827e-2f + t2 * (-1.388731625493765e-3f + t2 * 2.443315711809948e-5f));
    // Rotate by q quarter turns.
    const float x = (q & 1) ? -sn : cs, y = (q & 1) ? cs : sn;
    cos_phi[c] = (q & 2) ? -x : x;
    sin_phi[c] = (q & 2) ? -y : y;
  }
}

// v = the normal branch's count of each pixel's mean lambda * b. True when some pixel needs the
// exact draw instead.
ERFINV_ROW_CLONES bool normal_counts(const float* b, const float* z, double lambda, int cols, double* v) {
  int exact = 0;
  for (int c = 0; c < cols; ++c) {
    const double mean = lambda * b[c];
    v[c] = normal_count(mean, z[c]);
    exact |= needs_exact_count(mean);
  }
  return exact;
}

// eq. 5: v = b + alpha sqrt(b / lambda + sigma^2), alpha drawn (z) or fixed (z null).
ERFINV_ROW_CLONES void alpha_row(const float* b, const float* z, double alpha, double shot, double read,
                                 int cols, double* v) {
  if (z)
    for (int c = 0; c < cols; ++c) v[c] = b[c] + z[c] * std::sqrt(b[c] * shot + read);
  else
    for (int c = 0; c < cols; ++c) v[c] = b[c] + alpha * std::sqrt(b[c] * shot + read);
}

// out = v / divisor + sigma * z (z null: no read noise), as float, quantized when levels > 0.
// A division, not a multiplication by 1 / lambda: that overflows for a subnormal lambda.
ERFINV_ROW_CLONES void finish_row(const double* v, double divisor, const float* z, double sigma, int cols,
                                  double levels, float* out) {
  if (z)
    for (int c = 0; c < cols; ++c) out[c] = static_cast<float>(v[c] / divisor + sigma * z[c]);
  else
    for (int c = 0; c < cols; ++c) out[c] = static_cast<float>(v[c] / divisor);
  if (levels > 0) quantize_row(out, out, cols, levels);
}

// Whether every value is finite and >= 0 (a vectorised cv::checkRange, which is scalar).
ERFINV_ROW_CLONES bool row_in_range(const float* b, int n) {
  int bad = 0;
  for (int c = 0; c < n; ++c) bad |= !(b[c] >= 0.0f && b[c] <= std::numeric_limits<float>::max());
  return !bad;
}

// r = sqrt(-2 log u1) times (cos phi, sin phi): the two standard normals.
ERFINV_ROW_CLONES void box_muller(const float* log_u1, int n, float* z1, float* z2) {
  for (int i = 0; i < n; ++i) {
    const float r = std::sqrt(std::max(-2.0f * log_u1[i], 0.0f));  // log(1) may round above 0
    z1[i] *= r, z2[i] *= r;
  }
}

// Standard normals z1, z2 for every pixel of rows [r0, r1) (cols each): pixel (r, c) takes the
// bits of derive_seed(derive_seed(seed, r), c) through Box-Muller (OpenCV's vectorised log).
// u1 is scratch of the same size.
void standard_normals(std::uint64_t seed, int r0, int r1, int cols, float* u1, float* z1, float* z2) {
  const int n = (r1 - r0) * cols;
  for (int r = r0; r < r1; ++r) {
    const std::size_t at = std::size_t(r - r0) * cols;
    box_muller_inputs(derive_seed(seed, static_cast<std::uint64_t>(r)), cols, u1 + at, z1 + at, z2 + at);
  }
  cv::hal::log32f(u1, u1, n);
  box_muller(u1, n, z1, z2);
}

// The exact counts of one row come from this index of the row's stream (no pixel's: pixels use
// 0 .. cols - 1), pixel c's from a CounterEngine keyed with output c of that.
constexpr std::uint64_t kExactStreamIndex = ~0ull;

// A counter-based engine for one pixel's exact count: its i-th value is derive_seed(key, i), so
// it needs no set-up. (A std::mt19937_64 per row costs ~2 us to seed, and a tracking frame of
// the Solvay scene has ~200 rows with a pixel below kPoissonNormalMinMean: 0.4 ms a frame.)
class CounterEngine {
 public:
  using result_type = std::uint64_t;
  explicit CounterEngine(std::uint64_t key) : key_(key) {}
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() { return derive_seed(key_, i_++); }

 private:
  std::uint64_t key_, i_ = 0;
};

template <class Engine>
double poisson_count_from(double mean, double z, Engine& rng) {
  if (!(mean > 0)) return 0.0;
  if (std::isinf(mean)) return mean;
  if (mean >= kPoissonNormalMinMean) return normal_count(mean, z);
  return static_cast<double>(boost::random::poisson_distribution<long long, double>(mean)(rng));
}
}  // namespace

double poisson_count(double mean, double z, std::mt19937_64& rng) { return poisson_count_from(mean, z, rng); }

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
  bool in_range = true;
  for (int r = 0; r < expected.rows && in_range; ++r) in_range = row_in_range(expected.ptr<float>(r), expected.cols);
  double lo = 0, hi = 0;
  if (!in_range) {
    cv::minMaxLoc(expected, &lo, &hi);
    throw InvalidArgument("expected image value", lo < 0 ? lo : hi,
                          "must be finite and >= 0 (a photo-electron intensity)");
  }
}

// Noise (and, for levels > 0, quantization to `levels` steps) of a checked `expected` into
// `out`, which has its size and type (it may be `expected`).
void noise_into(const cv::Mat& expected, const NoiseModel& model, std::uint64_t seed, double levels,
                cv::Mat& out, bool parallel = true) {
  const double lambda = model.lambda, sigma = model.sigma;
  const bool alpha_mode = model.mode == NoiseMode::AlphaSampling;
  const bool fixed_alpha = alpha_mode && !std::isnan(model.alpha);
  const bool shot_normals = alpha_mode ? !fixed_alpha : lambda > 0;
  const bool read_normals = !alpha_mode && sigma > 0;
  const int cols = out.cols;
  const int block_rows = std::max(1, kBlockPixels / cols);
  const double stripes = std::max(1.0, std::ceil(double(out.rows) / block_rows));
  const auto rows_into = [&](const cv::Range& rows) {
    const std::size_t block = shot_normals || read_normals ? std::size_t(block_rows) * cols : 0;
    thread_local std::vector<float> z1, z2, u1;  // a stream's frames reuse them
    thread_local std::vector<double> v;
    z1.resize(block), z2.resize(block), u1.resize(block), v.resize(cols);
    for (int r0 = rows.start; r0 < rows.end; r0 += block_rows) {
      const int r1 = std::min(rows.end, r0 + block_rows);
      if (block) standard_normals(seed, r0, r1, cols, u1.data(), z1.data(), z2.data());
      for (int r = r0; r < r1; ++r) {
        const float* b = expected.ptr<float>(r);
        const float* zs = block ? z1.data() + (r - r0) * cols : nullptr;
        const float* zr = read_normals ? z2.data() + (r - r0) * cols : nullptr;
        double divisor = 1.0;
        if (alpha_mode) {
          alpha_row(b, fixed_alpha ? nullptr : zs, model.alpha, lambda > 0 ? 1.0 / lambda : 0.0,
                    sigma * sigma, cols, v.data());  // eq. 5-7
        } else if (lambda > 0) {
          if (normal_counts(b, zs, lambda, cols, v.data())) {
            const std::uint64_t exact = derive_seed(derive_seed(seed, static_cast<std::uint64_t>(r)), kExactStreamIndex);
            for (int c = 0; c < cols; ++c) {
              const double mean = lambda * b[c];
              if (!needs_exact_count(mean)) continue;
              CounterEngine rng(derive_seed(exact, static_cast<std::uint64_t>(c)));
              v[c] = poisson_count_from(mean, 0.0, rng);
            }
          }
          divisor = lambda;
        } else {
          std::copy(b, b + cols, v.begin());
        }
        finish_row(v.data(), divisor, zr, sigma, cols, levels, out.ptr<float>(r));
      }
    }
  };
  if (parallel)
    cv::parallel_for_(cv::Range(0, out.rows), rows_into, stripes);
  else
    rows_into(cv::Range(0, out.rows));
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
                           int bit_depth, cv::Mat& out, bool parallel) {
  const double levels = max_digital_number(bit_depth);
  check_expected(expected, model);
  if (model.is_noiseless()) return quantize(expected, bit_depth, out);
  out.create(expected.size(), CV_32FC1);
  noise_into(expected, model, seed, levels, out, parallel);
}

}  // namespace erfinv_stage
