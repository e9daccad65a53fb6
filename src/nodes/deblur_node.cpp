// The deblur nodelet as a plain node: the same DeblurNodelet class, loaded through pluginlib.
#include "erfinv_stage/ros/node_main.hpp"

int main(int argc, char** argv) {
  return erfinv_stage::run_nodelet_as_node(argc, argv, "deblur", "erfinv_stage/DeblurNodelet");
}
