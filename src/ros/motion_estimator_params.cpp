#include "erfinv_stage/ros/motion_estimator_params.hpp"

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/ros/camera_params.hpp"
#include "erfinv_stage/ros/params.hpp"

namespace erfinv_stage {

MotionEstimatorParams load_motion_estimator_params(const ros::NodeHandle& pnh) {
  using namespace params;
  MotionEstimatorParams p;
  MoveObservationOptions& s = p.observation;
  TrackerOptions& t = s.tracker;
  t.method = tracking_method_from_string(get_one_of(pnh, "method", "template", {"template", "klt"}));
  t.cost = get_one_of(pnh, "template_cost", "ssd", {"ssd", "zncc"}) == "zncc" ? TemplateCost::Zncc
                                                                            : TemplateCost::Ssd;
  t.template_width = get_int_in_range(pnh, "template_width", t.template_width, 16, 100000);
  t.template_height = get_int_in_range(pnh, "template_height", t.template_height, 16, 100000);
  t.pyramid_levels = get_int_in_range(pnh, "pyramid_levels", t.pyramid_levels, 1, 6);
  t.sampling = get_int_in_range(pnh, "template_sampling", t.sampling, 1, 8);
  t.max_iterations = get_int_in_range(pnh, "max_iterations", t.max_iterations, 1, 1000);
  t.min_zncc = get_in_range(pnh, "min_zncc", t.min_zncc, -1.0, 1.0);
  t.min_texture = get_non_negative(pnh, "min_texture", t.min_texture);
  t.klt_max_features = get_int_in_range(pnh, "klt_max_features", t.klt_max_features, 4, 10000);
  t.klt_window = get_int_in_range(pnh, "klt_window", t.klt_window, 3, 101);
  t.klt_pyramid_levels = get_int_in_range(pnh, "klt_pyramid_levels", t.klt_pyramid_levels, 0, 8);
  t.klt_min_features = get_int_in_range(pnh, "klt_min_features", t.klt_min_features, 3, t.klt_max_features);
  t.klt_inlier_px = get_positive(pnh, "klt_inlier_px", t.klt_inlier_px);

  ImageToStage& capture = s.geometry.capture;
  capture.px_per_mm = get_positive(pnh, "px_per_mm", capture.px_per_mm);
  capture.angle_deg = get_in_range(pnh, "motion_angle_deg", capture.angle_deg, -360, 360);
  p.stream_mode = stream_mode_from_string(
      get_one_of(pnh, "stream_mode", "second_camera", {"second_camera", "pulse_train", "none"}));
  s.geometry.tracking =
      p.stream_mode == StreamMode::SecondCamera ? image_to_stage(load_tracking_camera(pnh).camera) : capture;

  MotionEstimateOptions& e = s.estimate;
  e.fit.max_latency = get_positive(pnh, "max_latency", e.fit.max_latency);
  e.fit.fit_scale = get_bool(pnh, "fit_scale", e.fit.fit_scale);
  e.fit.max_jumps = get_int_in_range(pnh, "max_jumps", e.fit.max_jumps, 0, 100);
  e.fit.min_jump = get_non_negative(pnh, "min_jump", e.fit.min_jump);
  e.fit.max_latency_stderr = get_positive(pnh, "max_latency_stderr", e.fit.max_latency_stderr);
  e.fit.max_scale_stderr = get_positive(pnh, "max_scale_stderr", e.fit.max_scale_stderr);
  e.fit.significance = get_in_range(pnh, "significance", e.fit.significance, 1e-12, 0.5);
  e.min_frames = get_int_in_range(pnh, "min_frames", e.min_frames, 3, 1000000);
  e.min_frames_in_window = get_int_in_range(pnh, "min_frames_in_window", e.min_frames_in_window, 0, 1000000);
  e.max_lost_fraction = get_in_range(pnh, "max_lost_fraction", e.max_lost_fraction, 0.0, 1.0);
  e.max_residual_rms = get_positive(pnh, "max_residual_rms", e.max_residual_rms);
  e.residual_correction = get_bool(pnh, "residual_correction", e.residual_correction);
  e.residual_smoothing = get_int_in_range(pnh, "residual_smoothing", e.residual_smoothing, 1, 101);
  e.output_dt = get_in_range(pnh, "output_dt", e.output_dt, 1e-5, 0.1);
  e.frames_share_trigger = get_bool(pnh, "frames_share_trigger", p.stream_mode == StreamMode::PulseTrain);

  s.frame_time_offset = get_in_range(pnh, "frame_time_offset", s.frame_time_offset, -1.0, 1.0);
  s.settle_time = get_in_range(pnh, "settle_time", s.settle_time, 0.01, 60.0);
  s.stream_margin = get_in_range(pnh, "stream_margin", s.stream_margin, 0.0, 10.0);
  s.early_estimate = p.stream_mode != StreamMode::PulseTrain;  // its pulses span the move
  s.max_wait = get_in_range(pnh, "max_wait", s.max_wait, 0.1, 600.0);
  p.frame_id = get_string(pnh, "frame_id", p.frame_id);
  p.frame_queue_size = get_int_in_range(pnh, "frame_queue_size", p.frame_queue_size, 1, 100000);
  try {  // the tracker options
    s.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(pnh.resolveName(e.parameter()), number(e.value()), e.bound());
  }
  return p;
}

}  // namespace erfinv_stage
