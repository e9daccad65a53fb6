// The one Richardson-Lucy entry point of the nodes: the deblur nodelet calls it for every
// exposure, the capture coordinator through evaluate_capture (experiment). It holds the options
// a user sets (their defaults and bounds: one place, read by ros/params.hpp's
// load_restore_options), checks the image and the PSF strictly, and times the run.
// richardson_lucy() (richardson_lucy.hpp) stays the library call behind it, with every engine
// option, weights, and a PSF that it normalises with a warning instead of refusing.
#pragma once

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

#include "erfinv_stage/deconvolution/rl_options.hpp"

namespace erfinv_stage {

constexpr int kMaxRestoreIterations = 2000;  // cfg/Deblur.cfg's slider ends here too
constexpr double kMaxRestoreDamping = 1.0;   // image units (the image is on [0, 1])
constexpr int kMaxRestoreThreads = 256;

struct RestoreOptions {
  int iterations = 30;                          // 1 .. kMaxRestoreIterations
  RlBoundary boundary = RlBoundary::Symmetric;  // the honest model of a real image's edges
  double damping = 0;                           // deconvlucy's DAMPAR, 0 .. kMaxRestoreDamping
  bool accelerate = false;                      // Biggs-Andrews vector extrapolation
  RlInit init = RlInit::Constant;               // constant 0.5 (scikit-image) or the observed
  int threads = 0;                              // 0 .. kMaxRestoreThreads; 0: OpenCV's default
  // Polled between iterations (thread-safe: an atomic load); true stops the run. Empty: never.
  std::function<bool()> cancelled;
};

// Throws InvalidArgument naming the option, its value and the bound.
void validate(const RestoreOptions& options);
// The library options of a restoration (everything else at richardson_lucy's defaults).
RlOptions to_rl_options(const RestoreOptions& options);

struct RestoreResult {
  cv::Mat image;            // CV_32F, the observed image's channels, not clipped; empty if cancelled
  int iterations = 0;       // iterations run
  bool cancelled = false;   // options.cancelled stopped the run before the last iteration
  double seconds = 0;       // compute time of the deconvolution
  std::string engine;       // richardson_lucy's engine name
  std::vector<std::string> warnings;
};

// `observed`: non-empty CV_32F or CV_64F, any channel count, finite. `psf`: a PSF kernel as
// validate_psf (core/psf.hpp) wants it: one channel, finite, non-negative, summing to 1 (a PSF
// that does not is refused, never silently rescaled), and no larger than the image.
// Throws InvalidArgument on bad options, image or PSF, naming the value and the bound.
RestoreResult restore(const cv::Mat& observed, const cv::Mat& psf, const RestoreOptions& options);

}  // namespace erfinv_stage
