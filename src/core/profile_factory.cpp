#include <cmath>

#include "dwell_profile.hpp"
#include "erfinv_profile.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/exposure_profile.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "gaussian_rtd_solver.hpp"
#include "linear_profile.hpp"
#include "parabolic_profile.hpp"
#include "rtd_shape_profile.hpp"

namespace erfinv_stage {

namespace {

std::string joined_names() {
  std::string s;
  for (const auto& n : profile_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// delta of a Gaussian RTD: given, or solved from the entry speed; both must agree if both given.
double gaussian_delta(const ProfileSpec& spec) {
  if (spec.delta > 0) {
    if (spec.entry_speed > 0) {
      const double v = gaussian_entry_speed(spec.gamma, spec.tau, spec.delta);
      if (std::fabs(v - spec.entry_speed) > 1e-9 * v)
        throw InvalidArgument("entry_speed", spec.entry_speed,
                              "conflicts with delta = " + number(spec.delta) +
                                  " mm, whose entry speed is " + number(v) +
                                  " mm/s; give entry_speed or delta, not both",
                              v);
    }
    return spec.delta;
  }
  if (spec.entry_speed == 0)
    throw InvalidArgument("entry_speed", spec.entry_speed,
                          "must be > 2 gamma / tau = " +
                              number(gaussian_min_entry_speed(spec.gamma, spec.tau)) +
                              " mm/s for a " + spec.name + " profile (or give delta > 0)",
                          gaussian_min_entry_speed(spec.gamma, spec.tau));
  return solve_delta(spec.gamma, spec.tau, spec.entry_speed);
}

}  // namespace

std::vector<std::string> profile_names() {
  return {"linear",        "parabolic", "erfinv",  "dwell", "uniform", "gaussian",
          "parabolic_rtd", "table",     "optimal"};
}

std::unique_ptr<ExposureProfile> make_profile(const ProfileSpec& spec) {
  require_positive("tau", spec.tau);
  require_positive("gamma", spec.gamma);
  require_non_negative("entry_speed", spec.entry_speed);
  require_non_negative("delta", spec.delta);
  const std::string& n = spec.name;
  if (n == "linear") return std::make_unique<LinearProfile>(spec.tau, spec.gamma);
  if (n == "parabolic") return std::make_unique<ParabolicProfile>(spec.tau, spec.gamma);
  if (n == "erfinv") return std::make_unique<ErfinvProfile>(spec.tau, spec.gamma, gaussian_delta(spec));
  if (n == "dwell") return std::make_unique<DwellProfile>(spec.tau, spec.gamma, spec.entry_speed);
  if (n == "uniform")
    return std::make_unique<RtdShapeProfile>(make_uniform_shape(), spec.tau, spec.gamma);
  if (n == "gaussian") {
    const double delta = gaussian_delta(spec);
    ErfinvProfile check(spec.tau, spec.gamma, delta);  // same bounds on delta as erfinv
    return std::make_unique<RtdShapeProfile>(make_gaussian_shape(delta), spec.tau, spec.gamma, delta);
  }
  if (n == "parabolic_rtd") {
    const auto k = parabolic_rtd_coefficients(spec.tau, spec.gamma, spec.entry_speed);
    return std::make_unique<RtdShapeProfile>(make_parabolic_shape(k.b, k.c, spec.gamma), spec.tau,
                                             spec.gamma);
  }
  if (n == "table")
    return std::make_unique<RtdShapeProfile>(
        make_table_shape(spec.table_y, spec.table_value, spec.gamma), spec.tau, spec.gamma);
  if (n == "optimal") {
    if (spec.table_y.empty())
      throw InvalidArgument("table_y size", 0.0,
                            "the optimal profile needs its samples: it is designed for the "
                            "stage's limits and the scene first (erfinv_plan --profile optimal, "
                            "or the planner's profile: optimal)");
    return std::make_unique<RtdShapeProfile>(
        make_acceleration_table_shape(spec.table_y, spec.table_value, spec.gamma), spec.tau,
        spec.gamma);
  }
  throw InvalidArgument("profile", "'" + n + "'", "unknown; must be one of: " + joined_names());
}

}  // namespace erfinv_stage
