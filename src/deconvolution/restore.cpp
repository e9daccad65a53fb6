#include "erfinv_stage/deconvolution/restore.hpp"

#include <chrono>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/deconvolution/richardson_lucy.hpp"

namespace erfinv_stage {

void validate(const RestoreOptions& o) {
  require_in_range("iterations", o.iterations, 1, kMaxRestoreIterations);
  require_in_range("damping", o.damping, 0.0, kMaxRestoreDamping);
  require_in_range("threads", o.threads, 0, kMaxRestoreThreads);
}

RlOptions to_rl_options(const RestoreOptions& o) {
  RlOptions rl;
  rl.iterations = o.iterations;
  rl.boundary = o.boundary;
  rl.damping = o.damping;
  rl.accelerate = o.accelerate;
  rl.init = o.init;
  rl.threads = o.threads;
  rl.cancelled = o.cancelled;
  return rl;
}

RestoreResult restore(const cv::Mat& observed, const cv::Mat& psf, const RestoreOptions& options) {
  validate(options);
  validate_psf(psf);  // richardson_lucy checks the image, and the PSF against the image's size
  const auto start = std::chrono::steady_clock::now();
  RlResult rl = richardson_lucy(observed, psf, to_rl_options(options));
  RestoreResult r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.image = rl.image;
  r.iterations = rl.iterations;
  r.cancelled = rl.cancelled;
  r.engine = rl.engine;
  r.warnings = std::move(rl.warnings);
  return r;
}

}  // namespace erfinv_stage
