// Input checks of richardson_lucy(): the PSF, the observed image and the weights.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace erfinv_stage {

// Returns the PSF as a continuous CV_32FC1 that sums to 1. Throws InvalidArgument when it is
// empty, multi-channel, not finite, negative (psf_tap_sum, core/psf.hpp), sums to <= 0, or is
// larger than `image` in either direction. A sum other than 1 (beyond 1e-6 relative) is normalised and reported in `warnings`.
cv::Mat prepare_psf(const cv::Mat& psf, cv::Size image, std::vector<std::string>& warnings);

// Throws InvalidArgument unless `image` is non-empty CV_32F/CV_64F, `weights` pass
// validate_weights for its size, and it is finite wherever the weight is > 0 (everywhere
// without weights).
void validate_observed(const cv::Mat& image, const cv::Mat& weights);

// Throws InvalidArgument unless `weights` is empty, or 1-channel float of `image` size, finite
// and >= 0 with at least one weight > 0.
void validate_weights(const cv::Mat& weights, cv::Size image);

}  // namespace erfinv_stage
