// The second (tracking) camera on the carriage, for stream_mode second_camera: its own
// intrinsics, sensor and distance to the scene, and where it looks relative to the capture
// camera. It rides the carriage, so it sees the same motion at its own magnification.
//
// Geometry (orthographic, flat scene; the capture camera's image is the scene's pixel grid):
//   its magnification is fx / Z_t along its columns and fy / Z_t along its rows (Z_t its
//   working_distance_mm), and its motion_angle_deg is the direction in which the scene content
//   moves in its image per +x of the carriage (taken in the camera's metric frame: with
//   fx != fy the pixel direction is (fx cos a, fy sin a)). A motion angle other than the capture
//   camera's is a rotation about the optical axis by (a_tracking - a_capture).
//   Its principal point looks at the scene point that the capture camera's principal point sees
//   displaced by offset_along_mm along the carriage's +x and offset_across_mm across it. In the
//   capture image that point lies at -px_per_mm * (along u + across w) from the capture
//   principal point, u the capture camera's image-motion direction and w = u turned by +90 deg
//   (for the default motion angle 180: +along toward +columns, +across toward +rows).
//
// Rendering (TrackingRenderer): the footprint of the tracking sensor on the scene is rendered at
// the scene's (the capture camera's) resolution by an ExposureRenderer, motion blur included,
// then resampled once to the tracking sensor by a fixed affine map (AffineResampler, bilinear, on
// the calling thread; Gaussian prefilter when the tracking camera is coarser than the scene). The
// map is the same for every frame, so its interpolation adds no frame-to-frame motion error; the
// motion itself is rendered with exact sub-pixel weights.
#pragma once

#include <opencv2/core.hpp>

#include "erfinv_stage/imaging/affine_resampler.hpp"
#include "erfinv_stage/imaging/camera_model.hpp"
#include "erfinv_stage/imaging/exposure_renderer.hpp"
#include "erfinv_stage/imaging/sampled_motion.hpp"

namespace erfinv_stage {

struct TrackingCamera {
  // A 640 x 480 camera with fx = fy = 2880 px at 180 mm: 16 px/mm (the capture camera's 8).
  CameraModel camera = [] {
    CameraModel c;
    c.focal_length_px = 2880.0;
    c.working_distance_mm = 180.0;
    c.sensor_width = 640;
    c.sensor_height = 480;
    c.bit_depth = 8;
    return c;
  }();
  double offset_along_mm = 5.0;   // mm, along the carriage's +x
  double offset_across_mm = 3.0;  // mm, across the travel (see above)
  // Throws InvalidArgument naming the setting and the bound.
  void validate() const;
};

class TrackingRenderer {
 public:
  // `capture`: the capture camera (the scene's pixel grid, square pixels); the scene centre is
  // seen by the capture camera's principal point from carriage position scene_center_x_mm.
  TrackingRenderer(const cv::Mat& scene, const CameraModel& capture, const TrackingCamera& tracking,
                   double scene_center_x_mm);

  const TrackingCamera& tracking() const { return tracking_; }
  // The footprint's size on the scene, px (the ExposureRenderer's sensor).
  cv::Size footprint_size() const { return footprint_.camera().effective_roi().size(); }
  // Tracking ROI pixel (columns, rows) -> footprint pixel.
  const cv::Matx23d& footprint_map() const { return map_; }
  // Scene pixel (columns, rows) that tracking ROI pixel `p` sees with the carriage at x.
  cv::Point2d scene_point(cv::Point2d p, double x) const;

  // Throws InvalidArgument (prefixed "tracking camera: ") unless the footprint stays inside the
  // scene for every carriage position in [x_min, x_max].
  void check_in_scene(double x_min, double x_max) const;
  // The sharp view with the carriage at x: CV_32FC1 of the tracking ROI's size.
  cv::Mat view(double x) const;
  // A short exposure centred on time t (ExposureRenderer::render_short), then resampled.
  cv::Mat render_short(const SampledMotion& motion, double t, double exposure) const;
  // The same into `out` (its buffer, and the footprint's per thread, reused when they fit).
  void render_short(const SampledMotion& motion, double t, double exposure, cv::Mat& out) const;

 private:
  struct Layout;
  static Layout layout(const CameraModel& capture, const TrackingCamera& tracking);
  TrackingRenderer(const cv::Mat& scene, const TrackingCamera& tracking, double scene_center_x_mm,
                   const Layout& layout);
  void resample(const cv::Mat& footprint, cv::Mat& out) const;

  TrackingCamera tracking_;
  cv::Matx23d map_;
  double prefilter_sigma_ = 0;  // footprint px
  ExposureRenderer footprint_;
  AffineResampler resampler_;  // footprint -> tracking ROI, by map_
};

}  // namespace erfinv_stage
