// The carriage's state for rviz and tf: joint_states (public, sensor_msgs/JointState, joint
// ~joint_name, m and m/s) and the tf stage_base -> carriage at ~joint_state_rate, plus the static
// carriage -> camera (~camera_xyz, ~camera_rpy). An unknown position (not homed) is NaN in
// joint_states and sends no tf: rviz must not draw a carriage where nobody knows it is.
#pragma once

#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include "erfinv_stage/ros/stage_driver_params.hpp"
#include "erfinv_stage/timing/stage_driver.hpp"

namespace erfinv_stage {

class StageStatePublisher {
 public:
  // `driver` and `params` must outlive this.
  StageStatePublisher(ros::NodeHandle& nh, const StageDriver& driver, const StageDriverParams& params);

 private:
  void publish_joint_state();
  void publish_static_camera();

  const StageDriver& driver_;
  const StageDriverParams& p_;
  ros::Publisher joint_pub_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  ros::Timer timer_;
};

}  // namespace erfinv_stage
