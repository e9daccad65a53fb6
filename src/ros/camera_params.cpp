#include "erfinv_stage/ros/camera_params.hpp"

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/ros/params.hpp"

namespace erfinv_stage {

using namespace params;

CameraModel load_camera_model(const ros::NodeHandle& nh, const std::string& prefix,
                              const CameraModel& defaults) {
  CameraModel cam = defaults;
  const auto key = [&](const char* name) { return prefix + name; };
  cam.focal_length_px = get_positive(nh, key("focal_length_px"), cam.focal_length_px);
  cam.focal_length_y_px = get_non_negative(nh, key("focal_length_y_px"), cam.focal_length_y_px);
  cam.working_distance_mm = get_positive(nh, key("working_distance_mm"), cam.working_distance_mm);
  cam.sensor_width = get_int_in_range(nh, key("sensor_width"), cam.sensor_width, 1, 100000);
  cam.sensor_height = get_int_in_range(nh, key("sensor_height"), cam.sensor_height, 1, 100000);
  const cv::Point2d centre((cam.sensor_width - 1) / 2.0, (cam.sensor_height - 1) / 2.0);
  cam.principal_x = get_in_range(nh, key("principal_x"), centre.x, 0.0, cam.sensor_width);
  cam.principal_y = get_in_range(nh, key("principal_y"), centre.y, 0.0, cam.sensor_height);
  cam.roi.x = get_int_in_range(nh, key("roi_x"), 0, 0, cam.sensor_width - 1);
  cam.roi.y = get_int_in_range(nh, key("roi_y"), 0, 0, cam.sensor_height - 1);
  cam.roi.width = get_int_in_range(nh, key("roi_width"), 0, 0, cam.sensor_width - cam.roi.x);
  cam.roi.height = get_int_in_range(nh, key("roi_height"), 0, 0, cam.sensor_height - cam.roi.y);
  if (cam.roi.width == 0 || cam.roi.height == 0) {
    if (cam.roi.x != 0 || cam.roi.y != 0 || cam.roi.width != cam.roi.height)
      throw InvalidArgument(nh.resolveName(key("roi_width")), std::to_string(cam.roi.width),
                            "roi_width and roi_height must both be > 0, or all roi_* 0 (full sensor)");
    cam.roi = cv::Rect();
  }
  cam.motion_angle_deg = get_in_range(nh, key("motion_angle_deg"), cam.motion_angle_deg, -360, 360);
  cam.bit_depth = get_int_in_range(nh, key("bit_depth"), cam.bit_depth, 8, 16);
  try {  // what the ranges cannot say (bit depth 8, 12 or 16, the sensor's pixel cap)
    cam.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(nh.resolveName(prefix + e.parameter()), number(e.value()), e.bound());
  }
  return cam;
}

TrackingCamera load_tracking_camera(const ros::NodeHandle& nh) {
  TrackingCamera t;
  t.camera = load_camera_model(nh, "tracking_camera/", t.camera);
  t.offset_along_mm = get_in_range(nh, "tracking_camera/offset_along_mm", t.offset_along_mm, -1e4, 1e4);
  t.offset_across_mm = get_in_range(nh, "tracking_camera/offset_across_mm", t.offset_across_mm, -1e4, 1e4);
  return t;
}

ImageToStage image_to_stage(const CameraModel& camera) {
  return ImageToStage{camera.px_per_mm(), camera.motion_angle_deg, camera.px_per_mm_rows()};
}

}  // namespace erfinv_stage
