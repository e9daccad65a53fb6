// A camera model and the tracking camera from parameters, and a camera's image motion per mm of
// carriage travel: the one place that turns intrinsics and a distance into the motion
// estimator's px/mm, so the mock camera that renders a view and the estimator that reads it use
// the same numbers (config/mock_camera.yaml, config/tracking_camera.yaml).
// Keys under `prefix` (e.g. "" or "tracking_camera/"): focal_length_px (fx), focal_length_y_px
// (fy; 0 = fx), principal_x / principal_y (cx, cy; default the sensor centre), working_distance_mm,
// sensor_width, sensor_height, roi_x, roi_y, roi_width, roi_height (all 0: the full sensor),
// motion_angle_deg, bit_depth. Checked: InvalidArgument names the resolved key, value and bound.
#pragma once

#include <ros/node_handle.h>

#include <string>

#include "erfinv_stage/imaging/camera_model.hpp"
#include "erfinv_stage/imaging/tracking_camera.hpp"
#include "erfinv_stage/motion/image_to_stage.hpp"

namespace erfinv_stage {

CameraModel load_camera_model(const ros::NodeHandle& nh, const std::string& prefix,
                              const CameraModel& defaults = {});
// The keys above under tracking_camera/, and tracking_camera/offset_along_mm, offset_across_mm.
TrackingCamera load_tracking_camera(const ros::NodeHandle& nh);
// fx / Z along the columns, fy / Z along the rows, at the camera's motion angle.
ImageToStage image_to_stage(const CameraModel& camera);

}  // namespace erfinv_stage
