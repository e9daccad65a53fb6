// Which trajectory should the lab fly? Every candidate profile (and, for those that follow the
// entry speed, every entry speed of a sweep) is planned under the stage's limits; the feasible
// ones are ranked by their predicted restoration error (restoration_error.hpp) and the lowest
// is the pick. A candidate the limits rule out is a row with the binding limit as its reason.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/design/restoration_error.hpp"

namespace erfinv_stage {

// The candidates, in the order of the rows: the paper's three, the entry-speed-matched
// parabolic RTD, stop-and-dwell and the optimised RTD.
std::vector<std::string> default_candidates();
// Whether a profile's window depends on the entry speed (so it is swept); linear, parabolic and
// uniform have their own (the planner changes speed outside the window).
bool follows_entry_speed(const std::string& profile);

struct RecommendationRequest {
  // Geometry, the window (profile.tau, profile.gamma; the name is ignored, and
  // profile.entry_speed is the sweep when entry_speeds is empty) and the stage limits.
  CaptureRequest capture;
  std::vector<double> entry_speeds;  // mm/s, swept for the profiles that follow it
  std::vector<std::string> candidates = default_candidates();
  double px_per_mm = 8.0;
  double t_final_max = 0;  // s, 0 = no limit
  RestorationModel model;
};

struct Candidate {
  std::string profile;
  double entry_speed = 0;  // the requested one; for linear/parabolic their own
  // The planned window's (feasible only): optimal may enter below entry_speed (free_entry in
  // optimal_rtd.hpp), the others enter at entry_speed.
  double window_entry_speed = 0;
  bool feasible = false;
  std::string reason;      // infeasible: the planner's or the optimiser's error (binding limit)
  std::string binding;     // infeasible: the limit that rules it out (binding_limit())
  std::string nearest;     // infeasible: "entry_speed 42.43" - the nearest feasible value, if any
  ProfileSpec spec;        // what to plan (for optimal: the designed samples)
  std::shared_ptr<const ExposureProfile> window;  // the planned window (feasible only)
  double t_final = 0;            // s
  double peak_accel = 0;         // whole move, mm/s^2
  double peak_accel_window = 0;  // mm/s^2
  double control_effort = 0;     // E of the window, mm s^-1.5
  double min_speed = 0;          // in the window, mm/s
  ErrorPrediction predicted;
};

struct Recommendation {
  std::vector<Candidate> candidates;
  int pick = -1;       // index into candidates; -1 when none is feasible
  std::string reason;  // why the pick (or why none)
};

// Near ties (within 0.1 %) go to the earlier candidate: a closed-form profile before the
// optimiser's samples of the same error. Throws InvalidArgument on a bad request (no entry
// speed, unknown candidate, bad model); infeasible candidates are rows, not errors.
Recommendation recommend(const RecommendationRequest& request);

// The limit an error names: v_min, v_max, a_max, j_max, travel, t_final_max, or "profile" (the
// profile's own range, e.g. erfinv's v_e > 2 gamma / tau).
std::string binding_limit(const InvalidArgument& error);

// "dwell at 50 mm/s" / "linear" / "optimal at 25 mm/s (entered at 24.01)".
std::string candidate_label(const Candidate& c);

}  // namespace erfinv_stage
