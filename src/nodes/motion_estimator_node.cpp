// The motion estimator as a plain node: the same MotionEstimatorNodelet class, through pluginlib.
#include "erfinv_stage/ros/node_main.hpp"

int main(int argc, char** argv) {
  return erfinv_stage::run_nodelet_as_node(argc, argv, "motion_estimator",
                                           "erfinv_stage/MotionEstimatorNodelet");
}
