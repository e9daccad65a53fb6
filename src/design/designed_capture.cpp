#include "erfinv_stage/design/designed_capture.hpp"

#include <cstdio>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/design/optimal_rtd.hpp"

namespace erfinv_stage {

RecommendationRequest recommendation_request(const CaptureRequest& request,
                                             const DesignSettings& s) {
  RecommendationRequest r;
  r.capture = request;
  r.entry_speeds = s.entry_speeds;
  r.px_per_mm = s.px_per_mm;
  r.t_final_max = s.t_final_max;
  r.model = s.model;
  return r;
}

bool is_designed_profile(const ProfileSpec& spec) {
  return spec.name == "recommend" || (spec.name == "optimal" && spec.table_y.empty());
}

DesignedCapture design_capture(const CaptureRequest& request, const DesignSettings& s) {
  DesignedCapture out;
  out.request = request;
  if (!is_designed_profile(request.profile)) return out;
  if (request.profile.name == "optimal") {
    OptimalRtdRequest o;
    o.capture = request;
    o.px_per_mm = s.px_per_mm;
    o.t_final_max = s.t_final_max;
    o.model = s.model;
    o.free_entry = true;  // entry_speed is the fastest it may enter at
    const OptimalRtd designed = design_optimal_rtd(o);
    out.request.profile = designed.spec;
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "optimal at %.4g mm/s (entered at %.4g): predicted MSE %.4g, window "
                  "acceleration bound %.4g mm/s^2, active: %s",
                  request.profile.entry_speed, designed.entry_speed, designed.predicted.mse,
                  designed.acceleration_bound, designed.active.c_str());
    out.summary = buf;
    return out;
  }
  out.recommendation = recommend(recommendation_request(request, s));
  if (out.recommendation.pick < 0)
    throw InvalidArgument("profile", "'recommend'", out.recommendation.reason);
  out.request.profile = out.recommendation.candidates[out.recommendation.pick].spec;
  out.summary = "recommend chose " + out.recommendation.reason;
  return out;
}

}  // namespace erfinv_stage
