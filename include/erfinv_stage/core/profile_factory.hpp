// Building an exposure profile by name: the one place that knows every profile.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "erfinv_stage/core/exposure_profile.hpp"

namespace erfinv_stage {

// What to build. `name` is one of profile_names():
//   linear, parabolic, uniform: tau, gamma (their entry speed is their own; entry_speed is
//     ignored: the planner changes speed outside the window);
//   erfinv (closed form), gaussian (general engine): entry_speed > 2 gamma/tau (delta is
//     solved) or delta; if both are given they must agree (else InvalidArgument);
//   dwell: entry_speed >= 4 gamma/tau (constant deceleration over gamma, rest, mirror);
//   parabolic_rtd: tau_r = c - b y^2 matched to entry_speed > 2 gamma/(3 tau) (so c > 0);
//   table: the RTD shape sampled at table_y (strictly ascending, either spanning
//     [-gamma, gamma] symmetrically or [0, gamma] and mirrored) with table_value > 0
//     (any scale; joined linearly, scaled to integrate to tau);
//   optimal: the designed RTD (erfinv_stage/design/optimal_rtd.hpp writes it): table_y and
//     table_value as for table, joined so that the acceleration is constant between samples
//     (1 / tau_r^2, the squared speed, linear in y). Without samples it cannot be built: the
//     design step (erfinv_plan --profile optimal, the planner's profile: optimal) fills them.
struct ProfileSpec {
  std::string name = "erfinv";
  double tau = 0.5;          // s
  double gamma = 3.0;        // mm
  double entry_speed = 0.0;  // mm/s
  double delta = 0.0;        // mm
  std::vector<double> table_y;
  std::vector<double> table_value;
};

// Throws InvalidArgument naming the parameter, its value and the bound.
std::unique_ptr<ExposureProfile> make_profile(const ProfileSpec& spec);
std::vector<std::string> profile_names();

}  // namespace erfinv_stage
