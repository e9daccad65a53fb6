#include "erfinv_stage/ros/mock_camera_params.hpp"

#include <sensor_msgs/image_encodings.h>
#include <tf2/LinearMath/Quaternion.h>

#include <cmath>
#include <sstream>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/imaging/scene.hpp"
#include "erfinv_stage/ros/camera_params.hpp"
#include "erfinv_stage/ros/params.hpp"

namespace erfinv_stage {

using namespace params;
namespace enc = sensor_msgs::image_encodings;

namespace {

void load_noise(const ros::NodeHandle& pnh, const std::string& prefix, NoiseModel& m, double lambda,
                double sigma) {
  m.lambda = get_non_negative(pnh, prefix + "shot_noise_lambda", lambda);
  m.sigma = get_non_negative(pnh, prefix + "read_noise_sigma", sigma);
  m.mode = noise_mode_from_string(get_one_of(pnh, prefix + "noise_mode", "sampled", {"sampled", "alpha"}));
  const bool fixed = get_bool(pnh, prefix + "noise_alpha_fixed", false);
  const double alpha = get_double(pnh, prefix + "noise_alpha", 1.0);
  m.alpha = fixed ? alpha : NAN;
}

}  // namespace

MockCameraParams load_mock_camera_params(const ros::NodeHandle& pnh) {
  MockCameraParams p;
  CaptureRenderSettings& s = p.settings;
  s.camera = load_camera_model(pnh, "", s.camera);
  const CameraModel& cam = s.camera;
  if (cam.fy() != cam.focal_length_px)
    throw InvalidArgument(pnh.resolveName("focal_length_y_px"), number(cam.focal_length_y_px),
                          "must be 0 or focal_length_px: the capture camera is rendered with square pixels");
  p.encoding = get_one_of(pnh, "encoding", p.encoding, {enc::MONO8, enc::MONO16, enc::TYPE_32FC1});
  if (p.encoding == enc::MONO8 && cam.bit_depth != 8)
    throw InvalidArgument(pnh.resolveName("encoding"), "'mono8'",
                          "needs bit_depth 8 (bit_depth is " + std::to_string(cam.bit_depth) +
                              "; use mono16 or 32FC1)");
  p.frame_id = get_string(pnh, "frame_id", p.frame_id);

  // The scene: a file (default: visp-images-data's Solvay) or a generated one.
  const std::string generator =
      get_one_of(pnh, "scene_generator", "none", {"none", "texture", "checkerboard", "bars"});
  const double scale = get_in_range(pnh, "scene_scale", 1.0, 1e-3, 100.0);
  s.seed = static_cast<std::uint64_t>(get_int_in_range(pnh, "seed", 1, 0, 2147483647));
  if (generator == "none") {
    p.scene = load_scene(get_string(pnh, "scene", default_scene_path()), scale);
  } else {
    const cv::Rect roi = cam.effective_roi();
    const int w = get_int_in_range(pnh, "scene_width", roi.width + 400, 1, 100000);
    const int h = get_int_in_range(pnh, "scene_height", roi.height + 200, 1, 100000);
    p.scene = generate_scene(generator, cv::Size(w, h), s.seed);
  }
  s.center_scene_on_exposure = get_bool(pnh, "center_scene_on_exposure", true);
  s.scene_center_x = get_double(pnh, "scene_center_x", s.scene_center_x);

  load_noise(pnh, "", s.noise, 10000.0, 0.002);
  load_noise(pnh, "stream_", s.stream_noise, 2000.0, 0.004);
  s.render_mode = render_mode_from_string(
      get_one_of(pnh, "render_mode", to_string(s.render_mode), {"fast", "reference"}));
  s.reference_max_step_px = get_in_range(pnh, "reference_max_step_px", 0.02, 1e-4, 1.0);
  s.stream_enabled = get_bool(pnh, "stream_enabled", true);
  p.stream_mode = stream_mode_from_string(
      get_one_of(pnh, "stream_mode", "second_camera", {"second_camera", "pulse_train", "none"}));
  if (!s.stream_enabled) p.stream_mode = StreamMode::None;
  s.stream_rate = get_in_range(pnh, "stream_rate", s.stream_rate, 0.1, 10000.0);
  s.stream_exposure = get_in_range(pnh, "stream_exposure", s.stream_exposure, 0.0, 1.0);
  s.stream_span = stream_span_from_string(
      get_one_of(pnh, "stream_span", to_string(s.stream_span), {"window", "move"}));
  s.stream_margin = get_in_range(pnh, "stream_margin", s.stream_margin, 0.0, 100.0);
  p.stream_queue_size = get_int_in_range(pnh, "stream_queue_size", p.stream_queue_size, 1, 1000000);
  p.stream_realtime_priority =
      get_int_in_range(pnh, "stream_realtime_priority", p.stream_realtime_priority, 0, 98);
  if (p.stream_mode == StreamMode::SecondCamera) {
    s.tracking = load_tracking_camera(pnh);
    p.tracking_encoding = s.tracking->camera.bit_depth == 8 ? enc::MONO8 : enc::MONO16;
    p.tracking_frame_id = get_string(pnh, "tracking_camera/frame_id", p.tracking_frame_id);
  }
  try {  // what the ranges above cannot say (stream_exposure <= 1 / rate)
    s.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(pnh.resolveName(e.parameter()), number(e.value()), e.bound());
  }
  return p;
}

geometry_msgs::TransformStamped tracking_camera_transform(const MockCameraParams& p) {
  geometry_msgs::TransformStamped tf;
  tf.header.frame_id = p.frame_id;
  tf.child_frame_id = p.tracking_frame_id;
  tf.transform.rotation.w = 1.0;
  if (!p.settings.tracking) return tf;
  const TrackingCamera& t = *p.settings.tracking;
  tf.transform.translation.x = t.offset_along_mm * 1e-3;
  tf.transform.translation.y = t.offset_across_mm * 1e-3;
  tf.transform.translation.z = (t.camera.working_distance_mm - p.settings.camera.working_distance_mm) * 1e-3;
  tf2::Quaternion q;
  q.setRPY(0, 0, (p.settings.camera.motion_angle_deg - t.camera.motion_angle_deg) * M_PI / 180.0);
  tf.transform.rotation.x = q.x();
  tf.transform.rotation.y = q.y();
  tf.transform.rotation.z = q.z();
  tf.transform.rotation.w = q.w();
  return tf;
}

std::string describe(const MockCameraParams& p) {
  const CameraModel& cam = p.settings.camera;
  const cv::Rect roi = cam.effective_roi();
  std::ostringstream out;
  out << roi.width << "x" << roi.height << " " << p.encoding << " (" << cam.bit_depth << " bit), "
      << cam.px_per_mm() << " px/mm, motion " << cam.motion_angle_deg << " deg, scene " << p.scene.cols
      << "x" << p.scene.rows << ", stream " << to_string(p.stream_mode);
  if (p.settings.tracking) {
    const TrackingCamera& t = *p.settings.tracking;
    out << " (tracking camera " << t.camera.effective_roi().width << "x" << t.camera.effective_roi().height
        << ", " << t.camera.px_per_mm() << " px/mm, offset " << t.offset_along_mm << " / "
        << t.offset_across_mm << " mm)";
  }
  return out.str();
}

}  // namespace erfinv_stage
