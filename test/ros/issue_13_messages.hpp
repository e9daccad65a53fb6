// The message of issue 13 that took the nodelet manager down, as `rostopic pub` sent it:
//   rostopic pub -1 /stage_driver/commanded erfinv_stage/StageTrajectory
//     '{trajectory_id: g, t: [0.0, 1.0e+300], x: [0.0, 1.0e+300], v: [0.0, 0.0], a: [0.0, 0.0],
//       exposure_end: 1.0e+300}'
// Shared by the unit test of the boundary checks and the robustness rostest.
#pragma once

#include <erfinv_stage/StageTrajectory.h>

namespace erfinv_stage {
namespace test {

inline StageTrajectory issue_13_trajectory() {
  StageTrajectory m;
  m.trajectory_id = "g";
  m.t = {0.0, 1e300};
  m.x = {0.0, 1e300};
  m.v = {0.0, 0.0};
  m.a = {0.0, 0.0};
  m.exposure_end = 1e300;
  return m;
}

}  // namespace test
}  // namespace erfinv_stage
