// Entry point: validation, channel split, PSF orientation (an N x 1 PSF is run on the
// transposed image by the row engine), initial estimate, edge taper, threads.
#include "erfinv_stage/deconvolution/richardson_lucy.hpp"

#include <vector>

#include "edge_taper.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "rl_engine.hpp"
#include "rl_validation.hpp"

namespace erfinv_stage {
namespace {

// Restores OpenCV's thread count on exit (it is a process-wide setting).
class ThreadCount {
 public:
  explicit ThreadCount(int threads) : previous_(cv::getNumThreads()), set_(threads > 0) {
    if (set_) cv::setNumThreads(threads);
  }
  ~ThreadCount() {
    if (set_) cv::setNumThreads(previous_);
  }

 private:
  int previous_;
  bool set_;
};

}  // namespace

RlResult richardson_lucy(const cv::Mat& observed, const cv::Mat& psf, const RlOptions& options,
                         const cv::Mat& weights) {
  validate(options);
  validate_observed(observed, weights);  // the weights too
  RlResult result;
  cv::Mat kernel = prepare_psf(psf, observed.size(), result.warnings);

  const bool one_d = kernel.rows == 1 || kernel.cols == 1;
  bool rows = false;
  switch (options.engine) {
    case RlEngine::Auto: rows = one_d; break;
    case RlEngine::Rows:
      if (!one_d)
        throw InvalidArgument("psf height", kernel.rows,
                              "the row engine needs a 1 x N or N x 1 PSF (got " +
                                  std::to_string(kernel.rows) + "x" + std::to_string(kernel.cols) +
                                  ")");
      rows = true;
      break;
    case RlEngine::Dft: rows = false; break;
  }
  const bool transpose = rows && kernel.rows > 1;  // N x 1: columns become rows

  ThreadCount threads(options.threads);
  // Float input is used in place (no copy: each 9 MB buffer touched first costs ~2300 page
  // faults, a large part of the run on a VM); nothing below writes into `img` unless it was
  // copied (weights mask, transposition, taper all make new buffers).
  cv::Mat img, w;
  if (observed.depth() == CV_32F)
    img = observed;
  else
    observed.convertTo(img, CV_32F);
  if (!weights.empty()) weights.convertTo(w, CV_32F);
  if (transpose) {
    img = img.t();
    if (!w.empty()) w = w.t();
    kernel = kernel.t();
  }
  std::vector<cv::Mat> channels;
  if (img.channels() == 1)
    channels.push_back(img);
  else
    cv::split(img, channels);

  std::vector<cv::Mat> restored;
  result.converged = options.stop_relative_change > 0;
  for (cv::Mat& g : channels) {
    RlChannelProblem pb;
    pb.observed = g.isContinuous() ? g : g.clone();
    pb.kernel = kernel.isContinuous() ? kernel : kernel.clone();
    if (!w.empty()) {
      pb.weights = w.isContinuous() ? w : w.clone();
      if (pb.observed.data == observed.data) pb.observed = pb.observed.clone();  // caller's
      pb.observed.setTo(0, pb.weights == 0);  // masked pixels may hold NaN
    }
    if (options.boundary == RlBoundary::Taper) pb.observed = edge_taper(pb.observed, pb.kernel);
    pb.init_value = static_cast<float>(options.init_value);
    if (options.init == RlInit::Constant) {
      // The row engine fills a constant start row by row itself (pb.init left empty).
      if (!rows) pb.init = cv::Mat(pb.observed.size(), CV_32F, cv::Scalar(options.init_value));
    } else {
      pb.init = pb.observed.clone();
      if (options.non_negative) pb.init = cv::max(pb.init, 0.0);
      if (!pb.weights.empty()) {
        // A masked pixel starts at the mean of the valid ones: RL cannot leave a 0 start.
        pb.init.setTo(cv::mean(pb.init, pb.weights > 0), pb.weights == 0);
      }
    }
    RlChannelResult r = rows ? rl_row_engine(pb, options) : rl_dft_engine(pb, options);
    result.iterations = std::max(result.iterations, r.iterations);
    result.converged = result.converged && r.converged;
    result.acceleration_fallbacks += r.acceleration_fallbacks;
    result.engine = r.engine;
    if (r.cancelled) {
      result.cancelled = true;
      result.converged = false;
      return result;  // no image: a partial estimate must not pass for a restoration
    }
    restored.push_back(r.estimate);
  }
  if (restored.size() == 1)
    result.image = restored[0];
  else
    cv::merge(restored, result.image);
  if (transpose) result.image = result.image.t();
  return result;
}

}  // namespace erfinv_stage
