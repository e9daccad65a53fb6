#include "erfinv_stage/imaging/tracking_camera.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

void TrackingCamera::validate() const {
  camera.validate();
  require_finite("offset_along_mm", offset_along_mm);
  require_finite("offset_across_mm", offset_across_mm);
}

// The footprint camera (the capture camera's pixel grid, sized to what the tracking sensor
// sees), its view offset, and the tracking ROI -> footprint map.
struct TrackingRenderer::Layout {
  CameraModel footprint;
  cv::Point2d view_offset;
  cv::Matx23d map;
  double sigma = 0;
};

TrackingRenderer::Layout TrackingRenderer::layout(const CameraModel& capture, const TrackingCamera& tracking) {
  capture.validate();
  tracking.validate();
  const CameraModel& t = tracking.camera;
  const double ppm = capture.px_per_mm();
  const cv::Point2d u = capture.image_motion_direction(), w(-u.y, u.x);
  const double phi = (capture.motion_angle_deg - t.motion_angle_deg) * M_PI / 180.0;
  // Tracking pixels -> mm on the scene (its own axes) -> the capture image's axes -> scene px.
  const cv::Matx22d rotation(std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi));
  const cv::Matx22d mm_per_px(t.working_distance_mm / t.focal_length_px, 0, 0,
                              t.working_distance_mm / t.fy());
  const cv::Matx22d m = ppm * rotation * mm_per_px;
  const cv::Rect roi = t.effective_roi();
  const cv::Point2d p = t.principal_point();
  const auto apply = [&](double x, double y) {
    return cv::Point2d(m(0, 0) * x + m(0, 1) * y, m(1, 0) * x + m(1, 1) * y);
  };
  const cv::Point2d origin = apply(roi.x - p.x, roi.y - p.y);  // of ROI pixel (0, 0)
  cv::Point2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const cv::Point2d c : {cv::Point2d(0, 0), cv::Point2d(roi.width - 1, 0),
                              cv::Point2d(0, roi.height - 1), cv::Point2d(roi.width - 1, roi.height - 1)}) {
    const cv::Point2d d = origin + apply(c.x, c.y);
    lo = {std::min(lo.x, d.x), std::min(lo.y, d.y)};
    hi = {std::max(hi.x, d.x), std::max(hi.y, d.y)};
  }
  Layout out;
  // Scene px per tracking px: above 1 the tracking camera is coarser; prefilter against aliasing.
  const double k = std::max(std::hypot(m(0, 0), m(1, 0)), std::hypot(m(0, 1), m(1, 1)));
  out.sigma = k > 1 ? 0.5 * std::sqrt(k * k - 1) : 0.0;
  const int margin = 2 + static_cast<int>(std::ceil(3 * out.sigma));
  out.footprint = capture;
  out.footprint.roi = cv::Rect();
  out.footprint.principal_x = out.footprint.principal_y = NAN;
  out.footprint.focal_length_y_px = 0;
  out.footprint.sensor_width = static_cast<int>(std::ceil(hi.x - lo.x)) + 1 + 2 * margin;
  out.footprint.sensor_height = static_cast<int>(std::ceil(hi.y - lo.y)) + 1 + 2 * margin;
  const cv::Point2d c_f((out.footprint.sensor_width - 1) / 2.0, (out.footprint.sensor_height - 1) / 2.0);
  out.view_offset = c_f - ppm * (tracking.offset_along_mm * u + tracking.offset_across_mm * w) + lo -
                    cv::Point2d(margin, margin);
  out.map = cv::Matx23d(m(0, 0), m(0, 1), origin.x - lo.x + margin,
                        m(1, 0), m(1, 1), origin.y - lo.y + margin);
  return out;
}

TrackingRenderer::TrackingRenderer(const cv::Mat& scene, const CameraModel& capture,
                                   const TrackingCamera& tracking, double scene_center_x_mm)
    : TrackingRenderer(scene, tracking, scene_center_x_mm, layout(capture, tracking)) {}

TrackingRenderer::TrackingRenderer(const cv::Mat& scene, const TrackingCamera& tracking,
                                   double scene_center_x_mm, const Layout& l)
    : tracking_(tracking),
      map_(l.map),
      prefilter_sigma_(l.sigma),
      footprint_(scene, l.footprint, scene_center_x_mm, l.view_offset),
      resampler_(l.map, footprint_.camera().effective_roi().size(), tracking.camera.effective_roi().size()) {}

cv::Point2d TrackingRenderer::scene_point(cv::Point2d p, double x) const {
  const cv::Point2d f(map_(0, 0) * p.x + map_(0, 1) * p.y + map_(0, 2),
                      map_(1, 0) * p.x + map_(1, 1) * p.y + map_(1, 2));
  return footprint_.view_origin(x) + f;
}

void TrackingRenderer::check_in_scene(double x_min, double x_max) const {
  try {
    footprint_.check_in_scene(x_min, x_max);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(e.parameter(), e.value(), "tracking camera: its footprint on the scene, " + e.bound(),
                          e.nearest_feasible());
  }
}

void TrackingRenderer::resample(const cv::Mat& footprint, cv::Mat& out) const {
  thread_local cv::Mat blurred;
  const cv::Mat* src = &footprint;
  if (prefilter_sigma_ > 0) {
    cv::GaussianBlur(footprint, blurred, cv::Size(), prefilter_sigma_);
    src = &blurred;
  }
  resampler_.apply(*src, out);
}

cv::Mat TrackingRenderer::view(double x) const {
  cv::Mat out;
  resample(footprint_.view(x), out);
  return out;
}

cv::Mat TrackingRenderer::render_short(const SampledMotion& motion, double t, double exposure) const {
  cv::Mat out;
  render_short(motion, t, exposure, out);
  return out;
}

void TrackingRenderer::render_short(const SampledMotion& motion, double t, double exposure,
                                    cv::Mat& out) const {
  thread_local cv::Mat footprint;
  footprint_.render_short(motion, t, exposure, footprint);
  resample(footprint, out);
}

}  // namespace erfinv_stage
