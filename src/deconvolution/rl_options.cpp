#include "erfinv_stage/deconvolution/rl_options.hpp"

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

std::string to_string(RlBoundary boundary) {
  switch (boundary) {
    case RlBoundary::Zero: return "zero";
    case RlBoundary::Symmetric: return "symmetric";
    case RlBoundary::Periodic: return "periodic";
    case RlBoundary::Taper: return "taper";
  }
  return "unknown";
}

RlBoundary parse_rl_boundary(const std::string& name) {
  if (name == "zero") return RlBoundary::Zero;
  if (name == "symmetric") return RlBoundary::Symmetric;
  if (name == "periodic") return RlBoundary::Periodic;
  if (name == "taper") return RlBoundary::Taper;
  throw std::invalid_argument("boundary '" + name +
                              "' is invalid: must be zero, symmetric, periodic or taper");
}

void validate(const RlOptions& o) {
  require_in_range("iterations", o.iterations, 0, 1000000);
  if (o.init == RlInit::Constant) require_positive("init_value", o.init_value);
  require_non_negative("damping", o.damping);
  require_non_negative("readout", o.readout);
  require_in_range("stop_relative_change", o.stop_relative_change, 0, 1);
  require_in_range("threads", o.threads, 0, 1024);
  require_at_least("fft_min_taps", o.fft_min_taps, 1);
}

}  // namespace erfinv_stage
