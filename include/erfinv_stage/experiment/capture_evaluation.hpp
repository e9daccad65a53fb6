// What one capture gives back: the exposure restored by Richardson-Lucy with the expected PSF
// and, when motion estimation produced one, with the refined PSF; each scored against the
// latent (sharp) view when that is known (mock camera). Used by the capture coordinator.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "erfinv_stage/deconvolution/restore.hpp"

namespace erfinv_stage {

struct Restoration {
  std::string psf_source;  // "expected", "measured", ...
  cv::Mat image;           // CV_32FC1, clipped to [0, 1]
  double mse = NAN;        // against the latent view; NaN without one
  double psnr = NAN;
  double seconds = 0;      // RL compute time
  int iterations = 0;
  std::vector<std::string> warnings;
};

struct CaptureEvaluation {
  double mse_blurred = NAN;  // the exposure itself against the latent view
  double psnr_blurred = NAN;
  std::vector<Restoration> restorations;  // expected first, then refined when given
  bool cancelled = false;  // options.cancelled stopped a restoration: it and later ones are missing
};

// One PSF to restore with, and its name in the report ("expected", "executed", "measured").
struct NamedPsf {
  std::string source;
  cv::Mat kernel;  // empty: skipped
};

// Restores `blurred` with each of `psfs` in order (empty kernels skipped) through restore() and
// scores the results; the same checks as below.
CaptureEvaluation evaluate_capture(const cv::Mat& blurred, const cv::Mat& latent,
                                   const std::vector<NamedPsf>& psfs, const RestoreOptions& options);

// Restores `blurred` with each PSF through restore() (deconvolution/restore.hpp) and scores the
// results. `blurred`: CV_32FC1 in [0, 1]. `latent`: empty, or the same size. `psf_refined` may
// be empty. Throws InvalidArgument on empty or mismatched images, bad options or a bad PSF.
CaptureEvaluation evaluate_capture(const cv::Mat& blurred, const cv::Mat& latent,
                                   const cv::Mat& psf_expected, const std::string& expected_source,
                                   const cv::Mat& psf_refined, const std::string& refined_source,
                                   const RestoreOptions& options);

// Writes latent.png (if any), blurred.png and restored_<source>.png (16-bit) into `dir`
// (created if missing) and returns the paths. Throws std::runtime_error on I/O failure.
std::vector<std::string> save_capture_images(const std::string& dir, const cv::Mat& blurred,
                                             const cv::Mat& latent,
                                             const CaptureEvaluation& evaluation);

}  // namespace erfinv_stage
