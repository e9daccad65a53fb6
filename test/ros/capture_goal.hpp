// The capture goal the coordinator rostests send: 50 -> 70 mm, exposure window around 60 mm,
// tau 0.5 s, entry speed 50 mm/s (within config/stage.yaml), 30 Richardson-Lucy iterations.
#pragma once

#include <erfinv_stage/CaptureAction.h>

#include <string>

namespace erfinv_stage {

inline CaptureGoal capture_goal(const std::string& profile, bool refine = true) {
  CaptureGoal g;
  g.spec.profile = profile;
  g.spec.x0 = 50;
  g.spec.xf = 70;
  g.spec.x_eps = 60;
  g.spec.tau = 0.5;
  g.spec.gamma = 3;
  g.spec.entry_speed = 50;
  g.refine_psf = refine;
  g.iterations = 30;
  return g;
}

}  // namespace erfinv_stage
