// Reading ROS parameters with a default and a check. A bad value (wrong type, NaN, out of range,
// not one of the allowed strings) throws InvalidArgument naming the fully
// resolved parameter, the value and the bound, e.g.
//   "/planner/v_max = -3 is invalid: must be >= 0"
//   "/planner/default_profile = 'foo' is invalid: must be one of linear, parabolic, erfinv"
// A nodelet calls these in onInit() inside try/catch(const InvalidArgument&) and stops with
// NODELET_FATAL(e.what()) (see PlannerNodelet). A missing parameter takes the default (which is
// checked too) and is written back to the server, so `rosparam get` shows what is in use.
#pragma once

#include <ros/node_handle.h>

#include <string>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/deconvolution/restore.hpp"

namespace erfinv_stage {

namespace params {

// Any finite number (an integer on the server is accepted as a double).
double get_double(const ros::NodeHandle& nh, const std::string& name, double default_value);
double get_positive(const ros::NodeHandle& nh, const std::string& name, double default_value);
double get_non_negative(const ros::NodeHandle& nh, const std::string& name, double default_value);
double get_in_range(const ros::NodeHandle& nh, const std::string& name, double default_value,
                    double lo, double hi);
// May be +-inf (YAML .inf / -.inf), never NaN.
double get_double_or_inf(const ros::NodeHandle& nh, const std::string& name, double default_value);
int get_int_in_range(const ros::NodeHandle& nh, const std::string& name, int default_value, int lo,
                     int hi);
bool get_bool(const ros::NodeHandle& nh, const std::string& name, bool default_value);
// Non-empty string.
std::string get_string(const ros::NodeHandle& nh, const std::string& name,
                       const std::string& default_value);
std::string get_one_of(const ros::NodeHandle& nh, const std::string& name,
                       const std::string& default_value, const std::vector<std::string>& allowed);

}  // namespace params

// config/stage.yaml, read from nh (the namespace the file was loaded into):
//   travel_min, travel_max [mm] (both 0: no travel limit; travel_min < travel_max otherwise),
//   v_max [mm/s], a_max [mm/s^2], j_max [mm/s^3] (>= 0; 0: no limit),
//   axis_direction (+1 or -1), frame_stage_base, frame_carriage, frame_camera.
struct StageFrames {
  std::string stage_base = "stage_base";
  std::string carriage = "carriage";
  std::string camera = "camera";
};

struct StageConfig {
  StageLimits limits;
  // +1: positive stage x is the drive's positive direction (DIR pin at its "forward" level);
  // -1: the axis is mounted the other way, so the driver inverts DIR. The planner and all
  // messages always use stage x along +x of stage_base.
  int axis_direction = 1;
  StageFrames frames;
};

// Defaults: the lab stage, 0..120 mm, v_max 250 mm/s, a_max 20000 mm/s^2, j_max 0.
StageConfig default_stage_config();
StageLimits load_stage_limits(const ros::NodeHandle& nh);
StageConfig load_stage_config(const ros::NodeHandle& nh);

// The Richardson-Lucy settings of a restoring node (deblur, coordinator), read from nh with
// RestoreOptions' defaults and bounds (deconvolution/restore.hpp): iterations, boundary
// (zero | symmetric | periodic | taper), damping, accelerate, init (constant | observed), threads.
RestoreOptions load_restore_options(const ros::NodeHandle& nh);

}  // namespace erfinv_stage
