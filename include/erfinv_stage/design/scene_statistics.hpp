// What the restoration-error model (restoration_error.hpp) knows of the scene: an isotropic
// power-law spectrum P(f) = amplitude * |f|^-exponent, f in cycles/px, for the periodogram
// |DFT(L - mean)|^2 / (W H) of images on [0, 1] (so the sum of P over a frame's frequencies,
// divided by W H, is the image variance); the mean and mean square of the intensity; and the
// intensity histogram (where restored values are clipped to [0, 1]). Natural images fall close
// to 1/f^2 (exponent 2); a scene with more fine texture falls slower.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace erfinv_stage {

struct SceneStatistics {
  double amplitude = 0;  // P at |f| = 1 cycle/px
  double exponent = 2;   // the fall-off, P ~ |f|^-exponent
  double mean = 0;       // mean intensity on [0, 1]
  double mean_square = 0;
  std::vector<double> histogram;  // fraction of pixels in equal bins over [0, 1]; sums to 1
  int images = 0;        // images it was fitted to; 0 = the default prior
};

// The default: exponent 2, mean 0.45, standard deviation 0.25 (the variance over a 256 x 256
// frame's band), intensities Beta-distributed with that mean and variance: about the grey
// photographs of Debian's visp-images-data.
SceneStatistics natural_scene_prior();

// Least-squares line through log P against log |f| of the images' periodograms from 2 px over
// the smallest side to 0.5 cycles/px: P averaged over every image and frequency in 24
// logarithmic bins of |f| (the arithmetic mean over images, as the MSE is), each bin weighted by
// the frequencies it holds (so the fit follows the high frequencies a blur removes); mean, mean
// square and a 32-bin histogram over all pixels. Throws InvalidArgument on no images, or an image that is empty, not CV_32FC1, not
// on [0, 1], smaller than 16 px or flat.
SceneStatistics fit_scene_statistics(const std::vector<cv::Mat>& images);

// For each column frequency fx = k / W (k = 0 .. W-1) of a W x H frame, the sum of P(fx, fy)
// over the H row frequencies fy = j / H, the DC term (0, 0) left out: the part of the spectrum a
// blur along the rows sees at fx. Throws InvalidArgument on a frame below 2 x 2 px.
std::vector<double> row_marginal(const SceneStatistics& scene, cv::Size frame);

// E[(clip(L + n, 0, 1) - L)^2] for n ~ N(0, variance) and L distributed as the histogram (bin
// centres): an error of that variance after the restored image is clipped to [0, 1].
double clipped_error(const SceneStatistics& scene, double variance);

// "exponent 2.31, amplitude 1.2e-4, mean 0.44 (19 images)" for reports.
std::string describe(const SceneStatistics& scene);

}  // namespace erfinv_stage
