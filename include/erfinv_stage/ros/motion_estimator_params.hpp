// The motion estimator nodelet's parameters (config/motion_estimator.yaml in its private
// namespace; in second_camera mode the tracking camera's under tracking_camera/, the same
// config/tracking_camera.yaml the mock camera reads), checked into MoveObservationOptions.
// The geometry: capture = ~px_per_mm and ~motion_angle_deg (the capture camera: the PSF's);
// tracking = the tracking camera's image_to_stage (~stream_mode second_camera) or the capture
// camera's (pulse_train: its own frames). Every key has a default; a bad value throws
// InvalidArgument naming the resolved key, the value and the bound.
#pragma once

#include <ros/node_handle.h>

#include <string>

#include "erfinv_stage/imaging/stream_mode.hpp"
#include "erfinv_stage/motion/move_observation.hpp"

namespace erfinv_stage {

struct MotionEstimatorParams {
  MoveObservationOptions observation;
  StreamMode stream_mode = StreamMode::SecondCamera;
  std::string frame_id = "stage_base";  // of ~measured_path
  int frame_queue_size = 2000;
};

MotionEstimatorParams load_motion_estimator_params(const ros::NodeHandle& pnh);

}  // namespace erfinv_stage
