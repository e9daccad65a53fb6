// The planner's design_* parameters (config/planner.yaml): what profile: optimal and
// profile: recommend minimise - the restoration-error model (noise, scene, RL settings) - and
// recommend's entry-speed sweep. The scene (an image or a directory of images) is fitted once,
// at start-up. Throws InvalidArgument naming the parameter, the value and the bound.
#pragma once

#include <ros/node_handle.h>

#include "erfinv_stage/design/designed_capture.hpp"

namespace erfinv_stage {

DesignSettings load_design_settings(const ros::NodeHandle& nh);

}  // namespace erfinv_stage
