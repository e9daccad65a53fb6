// The expected restoration error (MSE per pixel) of a motion-blur PSF, before any image is
// taken: the blur, the camera noise of the paper's eq. 5 and the scene's power spectrum go in,
// the mean squared error of the Richardson-Lucy restoration against the sharp scene comes out.
// ROS-free, closed form in the frequency domain, fast enough to be an optimiser's objective.
//
// The model (docs/recommendation.md derives it and shows how well it ranks measured RL errors):
//   - RL linearised about a flat image is the Landweber iteration with unit step, so after k
//     iterations from a flat start the restored spectrum is R_k = (1 - (1 - |K|^2)^k) / K.
//     Its error at frequency f, with q = (1 - |K(f)|^2)^k and the scene spectrum P(f):
//         P(f) q^2                     (detail RL has not recovered yet)
//       + s^2 (1 - q)^2 / |K(f)|^2     (noise RL has amplified)
//     with the noise variance s^2 = sigma^2 + mean / lambda (eq. 5 averaged over the image).
//     The MSE is the sum over the frame's frequencies divided by W H (Parseval). The blur is
//     along the rows, so only the row marginal of P enters (scene_statistics.hpp). The noise
//     part, a per-pixel variance, is then taken through the restored image's clip to [0, 1]
//     over the scene's intensity histogram (clipped_error): dark and bright pixels lose up to
//     half of it.
//   - Wiener (the MMSE linear filter, which RL is not): P s^2 / (|K|^2 P + s^2). A lower bound,
//     offered for comparison; it ranks RL's errors worse (docs/recommendation.md).
//   - Border term, for RL boundary models other than symmetric: zero padding assumes a black
//     scene outside the frame, so RL piles the missing light into the edge columns. That error
//     is RL's own on a flat row at the scene's mean (the deconvolution component runs it, one
//     row of the frame's width), scaled by mean_square / mean^2. Symmetric RL is consistent with
//     a mirrored scene and restores a flat row exactly: no border term.
// Where it departs from RL: RL is multiplicative and non-negative (the model is linear), the
// observed image is clipped to [0, 1] before RL and the restored detail error after it (the
// model clips only the noise, and as if it were Gaussian and independent of the scene), the
// noise of eq. 5 varies with the local intensity (the model uses its mean), and a real scene is
// only roughly a power law.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "erfinv_stage/deconvolution/rl_options.hpp"
#include "erfinv_stage/design/scene_statistics.hpp"

namespace erfinv_stage {

enum class ErrorPredictor { RichardsonLucy, Wiener };
std::string to_string(ErrorPredictor predictor);
// "rl" or "wiener"; throws InvalidArgument otherwise.
ErrorPredictor parse_error_predictor(const std::string& name);

struct RestorationModel {
  SceneStatistics scene = natural_scene_prior();
  double lambda = 0;     // shot-noise intensity of eq. 5 (photo-electrons at full scale), 0 = none
  double sigma = 0.002;  // read-noise standard deviation on [0, 1]
  cv::Size frame{256, 256};  // the restored image, px (the blur runs along its rows)
  int iterations = 30;       // Richardson-Lucy iterations
  RlBoundary boundary = RlBoundary::Symmetric;
  ErrorPredictor predictor = ErrorPredictor::RichardsonLucy;
};

// Throws InvalidArgument naming the field and the bound.
void validate(const RestorationModel& model);

struct ErrorPrediction {
  double mse = 0;       // spectral + border: the whole frame
  double spectral = 0;  // the frequency-domain part
  double border = 0;    // the boundary model's part (0 for symmetric RL)
  // The interior (interior_border columns dropped at each side): spectral + the border term
  // over the interior columns (zero-padding artefacts reach past half a kernel).
  double interior = 0;
};

class RestorationErrorPredictor {
 public:
  // Throws InvalidArgument on a bad model (validate).
  explicit RestorationErrorPredictor(RestorationModel model);
  const RestorationModel& model() const { return model_; }
  // `psf`: a 1 x N kernel (N odd, along the rows, psf.hpp at 0 degrees), finite, >= 0, summing
  // to 1, no wider than the frame; interior_border in [0, W/2). Throws InvalidArgument otherwise.
  ErrorPrediction predict(const cv::Mat& psf, int interior_border = 0) const;
  double noise_variance() const { return noise_variance_; }

 private:
  RestorationModel model_;
  std::vector<double> marginal_;  // row marginal of the spectrum (scene_statistics.hpp)
  cv::Mat spectrum_2d_;           // P on the frame's grid, Wiener only
  double noise_variance_ = 0;
};

}  // namespace erfinv_stage
