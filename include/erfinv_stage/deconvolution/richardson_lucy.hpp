// Richardson-Lucy deconvolution of float images with any PSF (1 x N along rows, N x 1,
// 2-D or a 1-D motion at an angle given as a 2-D kernel). Colour images are restored per
// channel. Model: observed = PSF (x) latent; the PSF tap at (r, c) moves light by
// (r - (rows-1)/2, c - (cols-1)/2) pixels (integer division, as scipy's 'same' convolution).
//
// One iteration (deconvlucy's form):  u <- max(0, u * H^T(ratio) / s)  with
//   ratio = W (g + R) / (H u + R + 1e-12), damped towards 1 when `damping` > 0,
//   s = H^T W (only with weights, or for the symmetric mode, whose H^T 1 != 1 for an
//   asymmetric PSF; scikit-image's zero mode has no s).
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "erfinv_stage/deconvolution/rl_options.hpp"

namespace erfinv_stage {

struct RlResult {
  cv::Mat image;             // CV_32F, the observed image's channel count
  int iterations = 0;        // iterations run (max over the independent problems)
  bool converged = false;    // every problem met stop_relative_change before `iterations`
  bool cancelled = false;    // options.cancelled stopped the run; `image` is then empty
  int acceleration_fallbacks = 0;  // extrapolated steps replaced by plain steps
  std::string engine;        // "rows-direct", "rows-fft" or "dft"
  std::vector<std::string> warnings;  // e.g. the PSF was normalised; the core does not print
};

// `observed`: CV_32F or CV_64F, any channel count, non-empty. `psf`: 1 channel, finite,
// non-negative, sum > 0 (normalised to 1 with a warning otherwise), not larger than the image.
// `weights` (optional): 1 channel, the image's size, finite, >= 0; a weight of 0 marks a bad
// pixel, whose observed value is ignored (it may then be NaN).
// Throws InvalidArgument on bad input.
RlResult richardson_lucy(const cv::Mat& observed, const cv::Mat& psf, const RlOptions& options,
                         const cv::Mat& weights = cv::Mat());

}  // namespace erfinv_stage
