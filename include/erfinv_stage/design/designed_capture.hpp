// Capture requests whose profile is a design step rather than a shape: "optimal" without its
// samples (design it for these limits and this scene), and "recommend" (choose among the
// candidates). design_capture() turns them into a request plan_capture() takes, and says what
// it chose and why: the planner nodelet and erfinv_plan use it.
#pragma once

#include <string>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/design/recommendation.hpp"
#include "erfinv_stage/design/restoration_error.hpp"

namespace erfinv_stage {

struct DesignSettings {
  RestorationModel model;
  double px_per_mm = 8.0;
  std::vector<double> entry_speeds;  // recommend's sweep; empty = the request's entry speed
  double t_final_max = 0;            // s, 0 = no limit
};

// The recommendation for a request and settings (the request's entry speed when the settings
// have no sweep).
RecommendationRequest recommendation_request(const CaptureRequest& request,
                                             const DesignSettings& settings);

// "optimal" with no samples, or "recommend".
bool is_designed_profile(const ProfileSpec& spec);

struct DesignedCapture {
  CaptureRequest request;  // profile replaced by the design (unchanged when not designed)
  std::string summary;     // what was chosen and why; empty when not designed
  Recommendation recommendation;  // recommend only: every candidate row
};

// Throws InvalidArgument when the design is infeasible (optimal: the binding limit) or when no
// candidate fits (recommend: the reason names every row's binding limit count).
DesignedCapture design_capture(const CaptureRequest& request, const DesignSettings& settings);

}  // namespace erfinv_stage
