// The mock camera nodelet's parameters (config/mock_camera.yaml in its private namespace, the
// tracking camera's under tracking_camera/, config/tracking_camera.yaml), read and checked into
// the imaging types. Every key has a default; a bad value throws InvalidArgument naming the
// resolved key, the value and the bound.
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <ros/node_handle.h>

#include <opencv2/core.hpp>

#include <string>

#include "erfinv_stage/imaging/capture_renderer.hpp"
#include "erfinv_stage/imaging/stream_mode.hpp"

namespace erfinv_stage {

struct MockCameraParams {
  CaptureRenderSettings settings;  // .tracking set in second_camera mode
  StreamMode stream_mode = StreamMode::SecondCamera;
  std::string encoding = "mono16";  // the capture camera's (and the pulse train's)
  std::string frame_id = "camera";
  std::string tracking_encoding = "mono8";  // mono8 at 8 bits, else mono16
  std::string tracking_frame_id = "tracking_camera";
  cv::Mat scene;
  int stream_queue_size = 2000;
  // SCHED_FIFO priority of the stream worker (0: normal scheduling), as a sensor's frames are
  // not held up by the host's other work.
  int stream_realtime_priority = 10;
};

MockCameraParams load_mock_camera_params(const ros::NodeHandle& pnh);
// One line for the start-up log: sensor, encoding, scale, motion angle, scene, stream.
std::string describe(const MockCameraParams& p);

// The tracking camera's mount as a static tf, parent frame_id -> tracking_frame_id (header stamp
// left to the caller), assuming the capture camera frame's axes are the carriage's (x along the
// travel, y across, z away from the scene): translation (offset_along, offset_across,
// Z_tracking - Z_capture) in m, and a yaw of the two motion angles' difference.
geometry_msgs::TransformStamped tracking_camera_transform(const MockCameraParams& p);

}  // namespace erfinv_stage
