// Options of the Richardson-Lucy deconvolution (richardson_lucy.hpp) and their validation.
#pragma once

#include <functional>
#include <string>

namespace erfinv_stage {

// How the unknown scene outside the image is modelled.
enum class RlBoundary {
  Zero,       // zero padding, 'same' output: exactly scikit-image's richardson_lucy
  Symmetric,  // mirror at the edge pixel (d c b a | a b c d), exact adjoint (halo folded back)
  Periodic,   // circular (wrap-around), as an FFT-based deconvlucy
  Taper       // periodic after MATLAB-style edge tapering of the observed image (edge_taper.hpp)
};
std::string to_string(RlBoundary boundary);
// "zero", "symmetric", "periodic", "taper"; throws InvalidArgument otherwise.
RlBoundary parse_rl_boundary(const std::string& name);

enum class RlInit {
  Constant,  // every pixel = init_value (scikit-image: 0.5)
  Observed   // the observed image (MATLAB deconvlucy)
};
std::string to_string(RlInit init);
// "constant", "observed"; throws InvalidArgument otherwise.
RlInit parse_rl_init(const std::string& name);

// Which engine runs a problem. Auto: a 1 x N (or N x 1) PSF uses the row engine, anything
// else the 2-D DFT engine.
enum class RlEngine { Auto, Rows, Dft };
// Convolution inside the row engine. Auto: direct for the plain iteration (no acceleration, no
// stopping rule: interleaved rows, faster than the FFT at every length measured); otherwise
// direct below fft_min_taps taps, else FFT.
enum class RlRowConvolution { Auto, Direct, Fft };

struct RlOptions {
  int iterations = 30;
  RlBoundary boundary = RlBoundary::Zero;
  RlInit init = RlInit::Constant;
  double init_value = 0.5;
  // deconvlucy's DAMPAR: deviations of the reblurred estimate from the data below about
  // `damping` (in image units, Poisson deviance sense) are not fitted further. 0 = off.
  double damping = 0;
  // Readout noise / background added to both the data and the model (deconvlucy's READOUT).
  double readout = 0;
  // Biggs-Andrews vector extrapolation (as in deconvlucy). Falls back to a plain step when
  // the extrapolated point is not finite.
  // The row engine extrapolates each row (an independent problem) with its own lambda.
  bool accelerate = false;
  // Stop when ||u_k+1 - u_k||_2 / ||u_k||_2 < stop_relative_change (0 = run all iterations).
  // In the row engine each row is an independent problem and stops on its own.
  double stop_relative_change = 0;
  // Clamp the estimate (and the weighted data) at 0. Does not change a result from
  // non-negative data and a non-negative start.
  bool non_negative = true;
  int threads = 0;  // 0 = OpenCV's default thread count
  RlEngine engine = RlEngine::Auto;
  RlRowConvolution row_convolution = RlRowConvolution::Auto;
  int fft_min_taps = 160;  // row engine, one row at a time: kernels this long use the FFT
  // 2-D engine: a rank-1 (separable, e.g. Gaussian) PSF runs as a row pass and a column pass of
  // direct vectorised correlation instead of DFTs (about 4x less work for 65x65).
  bool separable = true;
  // Polled between iterations (by every thread of the row engine: must be thread-safe, e.g. an
  // atomic load); when it returns true the run stops and RlResult::cancelled says so. Empty:
  // never cancelled.
  std::function<bool()> cancelled;
};

// Throws InvalidArgument naming the option and the bound.
void validate(const RlOptions& options);

}  // namespace erfinv_stage
