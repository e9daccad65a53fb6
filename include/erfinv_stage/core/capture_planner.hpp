// The capture planner: a whole executable move that starts at rest at x0, reaches the exposure
// entry within the stage limits, flies the window exactly per profile, and rests at xf.
#pragma once

#include <limits>
#include <memory>

#include "erfinv_stage/core/exposure_profile.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/core/trajectory.hpp"

namespace erfinv_stage {

// The latest start time, s: plan times beyond it lose the double's sub-nanosecond resolution
// that step timing needs (2^53 ns is 104 days), and ROS stamps them as durations.
constexpr double kMaxStartTime = 1e6;

struct StageLimits {
  double travel_min = -std::numeric_limits<double>::infinity();  // mm
  double travel_max = std::numeric_limits<double>::infinity();   // mm
  double v_max = 0;  // mm/s, 0 = no limit
  double a_max = 0;  // mm/s^2, 0 = no limit
  double j_max = 0;  // mm/s^3, 0 = no limit
  // The lowest speed allowed during the exposure, for a platform that must keep moving (a
  // mobile robot cannot stop): the window's minimum speed must be >= v_min. mm/s, 0 = no limit.
  double v_min = 0;
};

struct CaptureRequest {
  ProfileSpec profile;  // tau, gamma, entry speed / delta
  double x0 = 0.0;      // mm (Table I, docs/MATH.md §2)
  double xf = 120.0;
  double x_eps = 60.0;
  double t0 = 0.0;      // s, 0 .. kMaxStartTime
  bool paper_timing = false;  // the paper's constant v_e outside the window (not executable)
  StageLimits limits;
};

struct CapturePlan {
  CaptureRequest request;
  std::shared_ptr<const ExposureProfile> profile;
  Trajectory move;  // absolute times, from t0 to t_final

  double t_center = 0, exposure_start = 0, exposure_end = 0, t_final = 0;  // s
  double peak_speed_window = 0, peak_accel_window = 0;  // mm/s, mm/s^2
  double peak_speed = 0, peak_accel = 0;                // whole move
  double entry_accel = 0;                                // mm/s^2
  double control_effort = 0;       // E over the window, mm s^-1.5
  double control_effort_move = 0;  // E over the whole move
  bool executable = true;  // false for paper_timing: it starts and ends at speed v_e
};

// Throws InvalidArgument naming the violated bound and, where one exists, the nearest
// feasible value (e.g. the minimum v_e = 2 gamma / tau, the largest v_e that fits a_max).
CapturePlan plan_capture(const CaptureRequest& request);

}  // namespace erfinv_stage
