// The capture coordinator as a plain node (same class as the nodelet).
#include "erfinv_stage/ros/node_main.hpp"

int main(int argc, char** argv) {
  return erfinv_stage::run_nodelet_as_node(argc, argv, "coordinator",
                                           "erfinv_stage/CaptureCoordinatorNodelet");
}
