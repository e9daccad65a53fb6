<?xml version="1.0"?>
<package format="3">
  <name>erfinv_stage</name>
  <version>0.1.0</version>
  <description>
    Driver stack for a camera on a fast linear stage that flies inverse-error-function
    exposure trajectories (Gaussian residence-time distribution), so that the motion-blur
    PSF is known before the shot and the image is restored by Richardson-Lucy deconvolution.
  </description>
  <maintainer email="maintainers@erfinv-stage.invalid">erfinv_stage maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>image_transport</depend>
  <depend>cv_bridge</depend>
  <depend>message_filters</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>rosbag</depend>
  <depend>camera_info_manager</depend>
  <depend>eigen</depend>
  <depend>boost</depend>
  <depend>libopencv-dev</depend>
  <depend>visp</depend>
  <depend>libgpiod-dev</depend>
  <depend>libaravis-dev</depend>
  <depend>libnlopt-cxx-dev</depend>

  <!-- The rviz Capture Monitor panel: rviz (Debian: librviz-dev to build against), Qt 5 Widgets
       and Qt Charts (Debian: qtbase5-dev, libqt5charts5-dev). -->
  <depend>rviz</depend>
  <depend>qtbase5-dev</depend>
  <depend>libqt5charts5-dev</depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
    <rviz plugin="${prefix}/rviz_plugins.xml"/>
  </export>
</package>
