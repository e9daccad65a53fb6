// Sensor noise on images scaled to [0, 1] (paper eq. 2-7).
//   Shot noise: photo-electrons n ~ Poisson(lambda * B) per pixel, read out as n / lambda, so
//   E = B and V = B / lambda. lambda is the photo-electron count at full scale; 0 = no shot noise.
//   Read (thermal) noise: additive Gaussian, standard deviation sigma.
// Two modes:
//   Sampled        I = Poisson(lambda B) / lambda + N(0, sigma^2): the physical draw.
//   AlphaSampling  the paper's eq. 5, I* = E[B] + alpha sqrt(V[B] + sigma^2), V[B] = B / lambda:
//                  alpha ~ N(0,1) per pixel (a Gaussian approximation of the same noise), or one
//                  fixed alpha for the whole image (|alpha| = 1 is the paper's worst case).
// Deterministic: the same (image, model, seed) gives the same noise, whatever the thread count:
// pixel (row, col)'s normals, and the uniforms of its exact count, come from counter-based
// draws of (seed, row, col).
// The result is not clipped: the camera's quantize() saturates it.
#pragma once

#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

namespace erfinv_stage {

enum class NoiseMode { Sampled, AlphaSampling };
std::string to_string(NoiseMode mode);
// "sampled" or "alpha"; throws InvalidArgument otherwise.
NoiseMode noise_mode_from_string(const std::string& name);

struct NoiseModel {
  double lambda = 0.0;  // photo-electrons at full scale (B = 1); 0 = no shot noise
  double sigma = 0.0;   // read-noise standard deviation on [0, 1]
  NoiseMode mode = NoiseMode::Sampled;
  double alpha = NAN;   // AlphaSampling only: NaN = drawn per pixel, else used for every pixel

  bool is_noiseless() const { return lambda == 0.0 && sigma == 0.0; }
  // Throws InvalidArgument on a negative or non-finite lambda or sigma, or an infinite alpha.
  void validate() const;
};

// Adds noise to the expected image `expected` (CV_32FC1, finite, >= 0; B in eq. 2). Returns a
// new CV_32FC1 image. Throws InvalidArgument on a bad model or image.
cv::Mat apply_noise(const cv::Mat& expected, const NoiseModel& model, std::uint64_t seed);
// The same into `out`, which may be `expected` itself; out's buffer is reused when it has the
// size and type (a frame stream allocates, and page-faults, nothing per frame).
void apply_noise(const cv::Mat& expected, const NoiseModel& model, std::uint64_t seed, cv::Mat& out);

// Photo-electron counts at or above this mean are drawn from the normal approximation of the
// Poisson law with its skewness (Cornish-Fisher) and a continuity correction,
// max(0, round(mean + sqrt(mean - 5/36) z + (z^2 - 1) / 6)), below it exactly: at mean 30 its
// CDF is within 3e-4 of the Poisson CDF, its mean and variance within 1e-4 and 1e-5 relative,
// its skewness within 0.6 %, all falling with the mean (docs/MATH.md, shot noise sampling).
constexpr double kPoissonNormalMinMean = 30.0;
// One count of Poisson(mean): `z` is the standard normal used at or above kPoissonNormalMinMean,
// `rng` draws the exact count below it. 0 for mean <= 0 (and for NaN); +inf for +inf.
double poisson_count(double mean, double z, std::mt19937_64& rng);

// apply_noise, then the camera's quantize(.., bit_depth), in one pass: the same bits as
// quantize(apply_noise(expected, model, seed), bit_depth). `out` may be `expected`.
// parallel false: on the calling thread alone, the same bits (each row draws from its own
// seed). The mock camera's stream worker runs at real-time priority and must not wait for a
// normal-priority pool thread.
void apply_noise_quantized(const cv::Mat& expected, const NoiseModel& model, std::uint64_t seed,
                           int bit_depth, cv::Mat& out, bool parallel = true);

// A seed for one image of a series (e.g. frame k of a capture), or one pixel's counter-based
// draw within a row: SplitMix64 (Steele, Lea, Flood 2014) output `index` of the stream seeded
// with `seed`, so neighbouring indices give unrelated values.
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace erfinv_stage
