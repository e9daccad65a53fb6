// rviz markers of a capture plan, in the stage frame, in metres (stage x [mm] / 1000 along +x).
//
// What the MarkerArray holds (namespace: what it draws):
//   (first)       a DELETEALL, so bars of an earlier, longer plan do not linger;
//   "speed":      LINE_STRIP of the whole move, drawn speed_offset_z below the path, one colour per
//                 point from slow (blue) through grey to fast (red), normalised to the peak speed;
//   "exposure":   LINE_LIST, one thick segment from x_eps - gamma to x_eps + gamma on the path,
//                 kExposureColour (pure magenta);
//   "points":     SPHERE_LIST at the entry (x_eps - gamma), x_eps and the exit (x_eps + gamma),
//                 sitting on top of the exposure segment (entry yellow, x_eps white, exit cyan);
//   "x_eps":      LINE_LIST, a vertical tick at x_eps as high as the tallest bar;
//   "rtd":        one CUBE per PSF pixel (ids 0..N-1), standing on the path (+z), height
//                 proportional to that pixel's share of the exposure (the PSF value), the
//                 tallest bar_height metres; the RTD as a bar plot;
//   "label":      TEXT_VIEW_FACING above the window: profile, delta, t_f, E.
// The nav_msgs/Path of the same move is drawn by rviz's Path display in kPathColour (pure green,
// config/erfinv_stage.rviz). The rviz check (test/checks/rviz_planner.sh) counts pixels of these
// two colours, so no other marker uses colours near them.
#pragma once

#include <visualization_msgs/MarkerArray.h>

#include <string>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/psf.hpp"

namespace erfinv_stage {

struct Rgb {
  float r, g, b;
};
constexpr Rgb kPathColour{0.0f, 1.0f, 0.0f};      // rviz Path display, 0;255;0
constexpr Rgb kExposureColour{1.0f, 0.0f, 1.0f};  // exposure-window segment, 255;0;255

struct PlanMarkerStyle {
  std::string frame_id = "stage_base";
  double bar_height = 0.02;      // m, tallest RTD bar
  double line_width = 0.0015;    // m, speed line
  double window_width = 0.0025;  // m, exposure segment
  double speed_offset_z = -0.004;  // m, the speed line sits below the path
  std::size_t max_line_points = 2000;  // the speed line is decimated to at most this many points
};

// `psf_1d` is the 1 x N PSF at 0 degrees (one bar per pixel, centre pixel on x_eps).
visualization_msgs::MarkerArray plan_markers(const CapturePlan& plan, const Psf& psf_1d,
                                             const PlanMarkerStyle& style);

// Speed colour map used along the path: u in [0, 1] (0 = at rest, 1 = peak speed).
Rgb speed_colour(double u);

}  // namespace erfinv_stage
