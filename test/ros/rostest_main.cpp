// The main() of every rostest gtest node (add_rostest_gtest links none): gtest, then ROS with
// two spinner threads so subscriptions and action feedback arrive while a test waits.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <string>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // rostest remaps the name to the test's test-name; this is the fallback for a manual run.
  const std::string exe(argv[0]);
  ros::init(argc, argv, exe.substr(exe.find_last_of('/') + 1));
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return rc;
}
