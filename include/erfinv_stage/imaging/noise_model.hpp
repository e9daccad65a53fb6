// Sensor noise on images scaled to [0, 1] (paper eq. 2-7).
//   Shot noise: photo-electrons n ~ Poisson(lambda * B) per pixel, read out as n / lambda, so
//   E = B and V = B / lambda. lambda is the photo-electron count at full scale; 0 = no shot noise.
//   Read (thermal) noise: additive Gaussian, standard deviation sigma.
// Two modes:
//   Sampled        I = Poisson(lambda B) / lambda + N(0, sigma^2): the physical draw.
//   AlphaSampling  the paper's eq. 5, I* = E[B] + alpha sqrt(V[B] + sigma^2), V[B] = B / lambda:
//                  alpha ~ N(0,1) per pixel (a Gaussian approximation of the same noise), or one
//                  fixed alpha for the whole image (|alpha| = 1 is the paper's worst case).
// Deterministic: the same (image, model, seed) gives the same noise, whatever the thread count
// (every image row has its own generator, seeded from (seed, row)).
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
// Poisson law, round(mean + sqrt(mean) z) (clamped at 0), below it exactly: the largest CDF
// difference is 0.0021 at mean 1000, falling as 1/sqrt(mean) (docs/MATH.md, shot noise sampling).
constexpr double kPoissonNormalMinMean = 1000.0;
// One count of Poisson(mean): `z` is the standard normal used above kPoissonNormalMinMean,
// `rng` draws the exact count below it. 0 for mean <= 0.
double poisson_count(double mean, double z, std::mt19937_64& rng);

// A seed for one image of a series (e.g. frame k of a capture): mixes the two with SplitMix64
// so that neighbouring indices give unrelated streams.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t index);

}  // namespace erfinv_stage
