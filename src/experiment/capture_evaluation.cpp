#include "erfinv_stage/experiment/capture_evaluation.hpp"

#include <opencv2/core.hpp>

#include <filesystem>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/image_io.hpp"
#include "erfinv_stage/experiment/image_quality.hpp"

namespace erfinv_stage {
namespace {

// Restored, clipped and scored; false when options.cancelled stopped it.
bool score(const cv::Mat& blurred, const cv::Mat& latent, const cv::Mat& psf,
           const std::string& source, const RestoreOptions& options, Restoration& r) {
  r.psf_source = source;
  RestoreResult rl = restore(blurred, psf, options);
  if (rl.cancelled) return false;
  r.seconds = rl.seconds;
  // As scikit-image's default clip: the restored image lives on the sensor's [0, 1].
  cv::min(cv::max(rl.image, 0.0), 1.0, r.image);
  r.iterations = rl.iterations;
  r.warnings = std::move(rl.warnings);
  if (!latent.empty()) {
    r.mse = mean_squared_error(r.image, latent);
    r.psnr = psnr_from_mse(r.mse);
  }
  return true;
}

}  // namespace

CaptureEvaluation evaluate_capture(const cv::Mat& blurred, const cv::Mat& latent,
                                   const std::vector<NamedPsf>& psfs, const RestoreOptions& options) {
  if (blurred.empty()) throw InvalidArgument("exposure pixels", 0, "the exposure image is empty");
  if (blurred.type() != CV_32FC1)
    throw InvalidArgument("exposure type", blurred.type(), "must be CV_32FC1 (" +
                          number(CV_32FC1) + ")");
  if (!latent.empty() && latent.size() != blurred.size())
    throw InvalidArgument("latent width", latent.cols,
                          "the latent view must match the exposure, " + number(blurred.cols) +
                              " x " + number(blurred.rows) + " px");
  CaptureEvaluation e;
  if (!latent.empty()) {
    e.mse_blurred = mean_squared_error(blurred, latent);
    e.psnr_blurred = psnr_from_mse(e.mse_blurred);
  }
  for (const NamedPsf& psf : psfs) {
    if (psf.kernel.empty()) continue;
    Restoration r;
    if (!score(blurred, latent, psf.kernel, psf.source, options, r)) {
      e.cancelled = true;
      break;
    }
    e.restorations.push_back(std::move(r));
  }
  return e;
}

CaptureEvaluation evaluate_capture(const cv::Mat& blurred, const cv::Mat& latent,
                                   const cv::Mat& psf_expected, const std::string& expected_source,
                                   const cv::Mat& psf_refined, const std::string& refined_source,
                                   const RestoreOptions& options) {
  if (psf_expected.empty()) throw InvalidArgument("psf kernel size", 0, "the expected PSF is empty");
  return evaluate_capture(blurred, latent,
                          {{expected_source, psf_expected}, {refined_source, psf_refined}}, options);
}

std::vector<std::string> save_capture_images(const std::string& dir, const cv::Mat& blurred,
                                             const cv::Mat& latent,
                                             const CaptureEvaluation& evaluation) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> paths;
  auto save = [&](const std::string& name, const cv::Mat& image) {
    const std::string path = (std::filesystem::path(dir) / name).string();
    write_image(path, image);
    paths.push_back(path);
  };
  if (!latent.empty()) save("latent.png", latent);
  save("blurred.png", blurred);
  for (const Restoration& r : evaluation.restorations) save("restored_" + r.psf_source + ".png", r.image);
  return paths;
}

}  // namespace erfinv_stage
