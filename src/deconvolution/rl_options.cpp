#include "erfinv_stage/deconvolution/rl_options.hpp"

#include "erfinv_stage/core/enum_names.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/resource_limits.hpp"

namespace erfinv_stage {

namespace {
constexpr EnumName<RlBoundary> kBoundaries[] = {{RlBoundary::Zero, "zero"},
                                                {RlBoundary::Symmetric, "symmetric"},
                                                {RlBoundary::Periodic, "periodic"},
                                                {RlBoundary::Taper, "taper"}};
constexpr EnumName<RlInit> kInits[] = {{RlInit::Constant, "constant"},
                                       {RlInit::Observed, "observed"}};
}  // namespace

std::string to_string(RlBoundary boundary) { return name_of(kBoundaries, boundary); }

RlBoundary parse_rl_boundary(const std::string& name) {
  return value_of(kBoundaries, "boundary", name);
}

std::string to_string(RlInit init) { return name_of(kInits, init); }

RlInit parse_rl_init(const std::string& name) { return value_of(kInits, "init", name); }

void validate(const RlOptions& o) {
  require_in_range("iterations", o.iterations, 0, limits::kIterations);
  if (o.init == RlInit::Constant) require_positive("init_value", o.init_value);
  require_non_negative("damping", o.damping);
  require_non_negative("readout", o.readout);
  require_in_range("stop_relative_change", o.stop_relative_change, 0, 1);
  require_in_range("threads", o.threads, 0, 1024);
  require_at_least("fft_min_taps", o.fft_min_taps, 1);
}

}  // namespace erfinv_stage
