// The two Richardson-Lucy engines behind richardson_lucy(): one channel, inputs already
// validated. Boundary Taper is run as Periodic (the caller tapers the observed image).
#pragma once

#include <opencv2/core.hpp>

#include <string>

#include "erfinv_stage/deconvolution/rl_options.hpp"

namespace erfinv_stage {

struct RlChannelProblem {
  cv::Mat observed;  // CV_32FC1, continuous; pixels of weight 0 set to 0
  cv::Mat weights;   // empty or CV_32FC1 continuous, observed's size
  cv::Mat kernel;    // CV_32FC1, continuous, sums to 1
  cv::Mat init;      // CV_32FC1 continuous initial estimate; row engine: empty = init_value
  float init_value = 0.5f;
};

struct RlChannelResult {
  cv::Mat estimate;
  int iterations = 0;
  bool converged = false;
  bool cancelled = false;
  int acceleration_fallbacks = 0;
  std::string engine;
};

// Row engine: kernel is 1 x N. Each row is an independent 1-D problem run through all its
// iterations while it stays in cache; rows are spread over threads with cv::parallel_for_.
RlChannelResult rl_row_engine(const RlChannelProblem& problem, const RlOptions& options);

// 2-D engine: any kernel, via OpenCV's DFT at optimal sizes with the kernel spectrum computed
// once.
RlChannelResult rl_dft_engine(const RlChannelProblem& problem, const RlOptions& options);

}  // namespace erfinv_stage
