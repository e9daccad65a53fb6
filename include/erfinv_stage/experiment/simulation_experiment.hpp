// The paper's simulation experiment (Sec. V-A). For every configuration (table row) and
// profile, on every latent image L:
//   1. B = K (x) L with the expected PSF K (1-D along rows), symmetric (mirror) boundary;
//   2. I* = B + alpha sqrt(B / lambda + sigma^2) (eq. 5, noise_model.hpp AlphaSampling), with
//      the alpha field seeded by (seed, image index) only: every profile and configuration of
//      an image sees the same field (common random numbers, so the t-tests are paired);
//   3. clip I* to [0, 1];
//   4. Richardson-Lucy with K, per RL boundary mode, clipped to [0, 1] (scikit-image's clip);
//   5. MSE, PSNR and SSIM against L over the full frame and over the interior (the frame less
//      the configuration's kernel half-length at each side along the motion).
// Every profile is planned as the Table I capture within config.limits (plan_capture); one
// that cannot be (e.g. erfinv at v_e <= 2 gamma / tau, dwell at v_e < 4 gamma / tau, a window
// beyond a_max or below v_min, a kernel wider than an image) is reported with the reason; the
// rest of the experiment goes on. "optimal" is designed for each row and RL boundary, and
// "recommend" is the pick among default_candidates() (design/recommendation.hpp) at the row's
// entry speed for that boundary: its reason names the pick.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "erfinv_stage/experiment/experiment_config.hpp"
#include "erfinv_stage/experiment/experiment_images.hpp"
#include "erfinv_stage/experiment/paired_statistics.hpp"

namespace erfinv_stage {

// B = K (x) L ('same' size; tap (r, c) moves light by (r - (rows-1)/2, c - (cols-1)/2) px,
// richardson_lucy.hpp's convention), outside pixels mirrored (d c b a | a b c d).
cv::Mat blur_symmetric(const cv::Mat& latent, const cv::Mat& psf);

struct ProfileOutcome {
  std::string profile;
  bool feasible = false;
  std::string reason;  // why the profile was not evaluated (infeasible only)
  int kernel_taps = 0;
  double delta = 0;           // Gaussian-RTD parameter, mm (0 where it does not apply)
  double control_effort = 0;  // E of the exposure window (eq. 15), mm s^-1.5
  // The restoration-error model's prediction for this row's RL boundary and region
  // (restoration_error.hpp: mse for the full frame, interior for the interior). NaN when
  // infeasible.
  double predicted_mse = NAN;
  // Per image, in the order of the images: the restored image against L ...
  std::vector<double> mse, psnr, ssim;
  // ... and the degraded input I* (before RL) against L.
  std::vector<double> observed_mse;
};

struct PairComparison {
  std::string a, b;  // profiles; the test is on mse(a) - mse(b)
  PairedTTest mse;
};

struct ConfigurationResult {
  Configuration configuration;
  std::string boundary;  // RL boundary: "zero" or "symmetric"
  std::string region;    // "full" or "interior"
  int border_px = 0;     // columns dropped at each side (interior)
  std::vector<ProfileOutcome> profiles;  // in the order of config.profiles
  std::vector<PairComparison> tests;     // every pair of feasible profiles, n >= 2
};

// How well the predicted error orders the measured one over the rows of one RL boundary and
// region: every feasible (configuration, profile) row, "recommend" left out (it repeats a row).
struct PredictorAgreement {
  std::string boundary, region;
  std::size_t n = 0;
  double spearman = NAN;  // rank correlation of predicted_mse and the mean MSE; NaN when n < 3
};

struct ExperimentResult {
  ExperimentConfig config;
  SceneStatistics scene;  // the model's scene statistics (fitted to the images unless given)
  std::vector<PredictorAgreement> agreement;  // per boundary, then region
  std::vector<std::string> image_names;
  // Configuration by configuration (table order), then boundary, then region (full, interior).
  std::vector<ConfigurationResult> rows;
  int restorations = 0;  // RL runs actually computed (identical cases are computed once)
};

// Throws InvalidArgument / std::invalid_argument on a bad config, no images, or an image
// that is not CV_32FC1 on [0, 1]. Infeasible configurations are results, not errors.
ExperimentResult run_experiment(const ExperimentConfig& config,
                                const std::vector<LatentImage>& images);

}  // namespace erfinv_stage
