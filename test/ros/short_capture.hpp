// The short erfinv capture the rostests run on the mock stage: home (0 mm) to 20 mm, exposure
// window around 10 mm, v_e 40 mm/s, within the lab stage's limits (config/stage.yaml).
#pragma once

#include "erfinv_stage/core/capture_planner.hpp"

namespace erfinv_stage {

inline CaptureRequest short_capture() {
  CaptureRequest req;
  req.profile.name = "erfinv";
  req.profile.entry_speed = 40.0;
  req.x0 = 0.0;
  req.xf = 20.0;
  req.x_eps = 10.0;
  req.limits.travel_min = 0;
  req.limits.travel_max = 120;
  req.limits.v_max = 250.0;
  req.limits.a_max = 20000.0;
  return req;
}

}  // namespace erfinv_stage
