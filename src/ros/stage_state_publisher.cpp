#include "erfinv_stage/ros/stage_state_publisher.hpp"

#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/JointState.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <cmath>

#include "erfinv_stage/ros/conversions.hpp"

namespace erfinv_stage {

StageStatePublisher::StageStatePublisher(ros::NodeHandle& nh, const StageDriver& driver,
                                         const StageDriverParams& params)
    : driver_(driver), p_(params) {
  joint_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
  publish_static_camera();
  timer_ = nh.createTimer(ros::Duration(1.0 / p_.joint_state_rate),
                          [this](const ros::TimerEvent&) { publish_joint_state(); });
}

void StageStatePublisher::publish_joint_state() {
  const bool moving = driver_.playing();
  const ExecutorProgress pr = driver_.progress();
  const double x = driver_.position_known() ? driver_.position() : NAN;
  const ros::Time now = ros::Time::now();
  sensor_msgs::JointState js;
  js.header.stamp = now;
  js.name = {p_.joint_name};
  js.position = {x * kMetresPerMm};
  js.velocity = {moving ? pr.velocity * kMetresPerMm : 0.0};
  joint_pub_.publish(js);
  if (std::isnan(x)) return;
  geometry_msgs::TransformStamped tf;
  tf.header.stamp = now;
  tf.header.frame_id = p_.stage.frames.stage_base;
  tf.child_frame_id = p_.stage.frames.carriage;
  tf.transform.translation.x = x * kMetresPerMm;
  tf.transform.rotation.w = 1.0;
  tf_.sendTransform(tf);
}

void StageStatePublisher::publish_static_camera() {
  geometry_msgs::TransformStamped tf;
  tf.header.stamp = ros::Time::now();
  tf.header.frame_id = p_.stage.frames.carriage;
  tf.child_frame_id = p_.stage.frames.camera;
  tf2::Quaternion q;
  q.setRPY(p_.camera_rpy[0], p_.camera_rpy[1], p_.camera_rpy[2]);
  tf.transform = tf2::toMsg(tf2::Transform(q, tf2::Vector3(p_.camera_xyz[0], p_.camera_xyz[1], p_.camera_xyz[2])));
  static_tf_.sendTransform(tf);
}

}  // namespace erfinv_stage
