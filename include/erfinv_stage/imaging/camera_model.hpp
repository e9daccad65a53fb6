// The camera on the carriage: magnification, sensor and ROI, the direction of image motion,
// and the digitisation (bit depth, quantization, saturation).
//
// Geometry (orthographic, flat scene parallel to the sensor): px_per_mm = f_px / Z, with f_px
// the focal length in pixels (focal length / pixel pitch) and Z the working distance in mm.
// Intrinsics as in sensor_msgs/CameraInfo's K: fx = focal_length_px, fy (0: = fx), principal
// point (cx, cy) in full-sensor pixels (NaN: the sensor centre, (size - 1) / 2). The principal
// point is the pixel that sees the scene point straight below the camera.
//
// Image-motion convention (the one the deblur and motion estimator must use):
//   motion_angle_deg is the direction, in the image (0 = +columns, 90 = +rows), in which the
//   scene content moves when the carriage moves +x. It is the PSF's angle_deg: the exposure is
//   B = K (x) L, with L the sharp view at the PSF centre and
//   K = psf_from_samples(..., px_per_mm, motion_angle_deg).
//   Default 180: the camera's columns run along the stage's +x, so a camera moving +x sees the
//   scene move toward -columns.
#pragma once

#include <opencv2/core.hpp>

#include <cmath>

namespace erfinv_stage {

// Magnification of an orthographic view of a flat scene, px/mm. Throws on non-positive input.
double px_per_mm(double focal_length_px, double working_distance_mm);

struct CameraModel {
  // The lab's camera (the paper's Ximea XiC, 1936 x 1216, 5.86 um pixels) with a 14 mm lens
  // (f = 2400 px) at 300 mm: 8 px/mm.
  double focal_length_px = 2400.0;    // fx
  double focal_length_y_px = 0.0;     // fy; 0: square pixels (= fx)
  double principal_x = NAN, principal_y = NAN;  // cx, cy; NaN: the sensor centre
  double working_distance_mm = 300.0;
  int sensor_width = 1936;
  int sensor_height = 1216;
  cv::Rect roi;  // in sensor pixels; empty = the full sensor
  double motion_angle_deg = 180.0;
  int bit_depth = 12;  // 8, 12 or 16

  double px_per_mm() const;       // along the columns: fx / Z
  double px_per_mm_rows() const;  // along the rows: fy / Z
  double fy() const { return focal_length_y_px > 0 ? focal_length_y_px : focal_length_px; }
  cv::Point2d principal_point() const;  // (cx, cy), the centre when unset
  cv::Rect effective_roi() const;  // roi, or the full sensor when roi is empty
  // Unit vector (columns, rows) of the scene-content motion per +x of the carriage.
  cv::Point2d image_motion_direction() const;
  // Throws InvalidArgument on a non-positive focal length, distance or sensor size, a negative
  // fy, a principal point off the sensor, an ROI outside the sensor, a non-finite angle or a bit
  // depth other than 8, 12 or 16.
  void validate() const;
};

// Largest digital number at `bit_depth` bits: 2^bits - 1. Throws unless bits is 8, 12 or 16.
int max_digital_number(int bit_depth);

// What the ADC does to an image on [0, 1] (1 = full scale): values above 1 saturate at 1,
// negative ones clip to 0, and the rest round to the nearest of 2^bits - 1 steps. Returns CV_32F
// on [0, 1] (DN / max DN). Throws on an empty or non-CV_32FC1 image or a NaN pixel.
cv::Mat quantize(const cv::Mat& image, int bit_depth);
// The same into `out` (which may be `image` itself; its buffer is reused when it fits).
void quantize(const cv::Mat& image, int bit_depth, cv::Mat& out);

}  // namespace erfinv_stage
