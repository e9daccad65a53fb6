// Runs one of the package's nodelets as a plain node (image_proc's pattern): the same class,
// loaded through pluginlib, with the node's remappings and private namespace.
#pragma once

#include <nodelet/loader.h>
#include <ros/ros.h>

#include <exception>
#include <string>

namespace erfinv_stage {

inline int run_nodelet_as_node(int argc, char** argv, const std::string& node_name,
                               const std::string& nodelet_type) {
  ros::init(argc, argv, node_name);
  nodelet::Loader loader;
  nodelet::M_string remappings(ros::names::getRemappings());
  nodelet::V_string my_argv(argv + 1, argv + argc);
  try {
    if (!loader.load(ros::this_node::getName(), nodelet_type, remappings, my_argv)) {
      ROS_FATAL("could not load nodelet %s", nodelet_type.c_str());
      return 1;
    }
  } catch (const std::exception& e) {  // a start-up error (the nodelet logged it): exit 1, no abort
    ROS_FATAL("%s did not start: %s", nodelet_type.c_str(), e.what());
    return 1;
  }
  ros::spin();
  return 0;
}

}  // namespace erfinv_stage
