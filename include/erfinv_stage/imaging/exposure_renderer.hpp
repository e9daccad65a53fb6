// Image formation: what the camera on the carriage records while the carriage moves.
//
// Where the scene sits: with the carriage at x, the sensor ROI sees the scene through the view
//   V_x(s) = S(s - p + c_scene + o - u * (x - x_c) * px_per_mm),
// s a sensor pixel, p the principal point (default the sensor centre), c_scene the scene's
// centre ((size - 1) / 2), o a fixed view offset (scene px; 0 but for a second camera's
// footprint, tracking_camera.hpp), u the camera's image-motion direction
// (camera_model.hpp: default 180 deg, so a camera moving +x sees the content move to -columns),
// and x_c the carriage position at which the sensor centre sees the scene centre. Sub-pixel
// views are bilinear (exact weights, see view()).
//
// A blurred exposure over [t_begin, t_end] is the time average of the views. Two renderers:
//   render_fast       B = K (x) L: the sharp view L at x_ref convolved with the PSF K of the
//                     motion over the window (psf_from_samples, centred on x_ref, at the camera's
//                     px_per_mm and motion_angle_deg). The window is the scene around the
//                     carriage position, padded by the kernel's half size.
//   render_reference  direct integration: the mean of sub-pixel-shifted views at time steps
//                     small enough that the carriage moves <= max_step_px between them.
// They agree to ~1e-4 RMS on natural scenes (test_imaging); the reference is for verification.
// Any view of a render that would leave the scene throws InvalidArgument saying by how much.
#pragma once

#include <opencv2/core.hpp>

#include "erfinv_stage/imaging/camera_model.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/imaging/sampled_motion.hpp"

namespace erfinv_stage {

class ExposureRenderer {
 public:
  // Validates the scene (scene.hpp) and the camera; the scene is shared, not copied. The
  // scene's pixels are the camera's, so it must have square pixels (fy = fx).
  ExposureRenderer(cv::Mat scene, CameraModel camera, double scene_center_x_mm,
                   cv::Point2d view_offset_px = {});

  const CameraModel& camera() const { return camera_; }
  const cv::Mat& scene() const { return scene_; }
  double scene_center_x_mm() const { return scene_center_x_; }
  double px_per_mm() const { return px_per_mm_; }

  // Scene coordinates (columns, rows) of the ROI's top-left pixel with the carriage at x.
  cv::Point2d view_origin(double x) const;
  // Throws InvalidArgument unless the ROI stays inside the scene for every carriage position in
  // [x_min, x_max]; the message gives the shortfall in px and mm and the nearest feasible x.
  void check_in_scene(double x_min, double x_max) const;
  // Carriage positions [lo, hi] over which the ROI stays inside the scene (lo > hi: none).
  std::pair<double, double> feasible_range() const;

  // The sharp view with the carriage at x (CV_32FC1, ROI size), bilinear with exact weights
  // (cv::warpAffine would round sub-pixel positions to 1/32 px).
  cv::Mat view(double x) const;

  // The PSF of the motion over [t_begin, t_end], centred on x_ref (source Executed).
  Psf psf(const SampledMotion& motion, double t_begin, double t_end, double x_ref) const;
  // B = K (x) view(x_ref). Fills *kernel with K when given.
  cv::Mat render_fast(const SampledMotion& motion, double t_begin, double t_end, double x_ref,
                      Psf* kernel = nullptr) const;
  cv::Mat render_reference(const SampledMotion& motion, double t_begin, double t_end,
                           double max_step_px = 0.02) const;
  // A short exposure of length `exposure` centred on time t (the carriage rests at its end
  // positions outside the sampled span); exposure 0 gives view(position(t)).
  cv::Mat render_short(const SampledMotion& motion, double t, double exposure) const;
  // The same into `out`, reusing its buffer when it fits, and the intermediate images kept per
  // thread: a frame stream allocates (and page-faults) nothing per frame.
  void render_short(const SampledMotion& motion, double t, double exposure, cv::Mat& out) const;

 private:
  void check_window(const SampledMotion& motion, double t_begin, double t_end) const;
  struct Scratch;  // the intermediate images of a render
  // render_fast into `out` (ROI size; its buffer reused), through `scratch`.
  void render_fast_into(const SampledMotion& motion, double t_begin, double t_end, double x_ref,
                        Psf* kernel, Scratch& scratch, cv::Mat& out) const;
  // The ROI grown by the pad into `out`, through `inside` (both reused when they fit).
  void padded_view(double x, int pad_x, int pad_y, cv::Mat& inside, cv::Mat& out) const;

  cv::Mat scene_;
  CameraModel camera_;
  double scene_center_x_;
  cv::Point2d view_offset_;
  double px_per_mm_;
  cv::Point2d u_;
};

}  // namespace erfinv_stage
