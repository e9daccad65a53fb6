// Image translation -> stage displacement.
//
// Sign: the camera rides the carriage, so the scene CONTENT moves opposite to the camera.
// angle_deg is the direction in the image (0 = +columns, 90 = +rows) in which the content moves
// when the carriage moves +x: camera_model.hpp's motion_angle_deg, also the PSF's angle_deg.
// Default 180: the camera's columns run along +x, so moving +x the content goes to -columns.
// One mm of carriage travel moves the content by g = (px_per_mm cos a, px_per_mm_rows sin a) px
// (px_per_mm_rows 0: square pixels, = px_per_mm), so a content displacement D = (dx, dy) px is
// a carriage displacement
//   d = D . g / |g|^2   (mm, along +x; (dx cos a + dy sin a) / px_per_mm for square pixels),
// and the perpendicular part D x g / |g| px should be ~0 (vibration, misalignment).
//
// StreamGeometry: the camera whose frames are tracked need not be the one whose PSF is wanted
// (second_camera: a tracking camera with its own magnification and angle); the tracked pixels
// are turned into mm with `tracking`, the measured PSF is drawn with `capture`.
#pragma once

namespace erfinv_stage {

struct ImageToStage {
  double px_per_mm = 8.0;       // along the image columns
  double angle_deg = 180.0;
  double px_per_mm_rows = 0.0;  // along the rows; 0: = px_per_mm

  // Throws InvalidArgument unless px_per_mm > 0, px_per_mm_rows >= 0 and the angle is finite.
  void validate() const;
  double along_track_mm(double dx_px, double dy_px) const;  // carriage displacement, mm
  double cross_track_px(double dx_px, double dy_px) const;  // perpendicular content motion, px
};

struct StreamGeometry {
  ImageToStage tracking;  // the stream's camera: tracked px -> stage mm
  ImageToStage capture;   // the long exposure's camera: the PSF's px_per_mm and angle_deg
  StreamGeometry() = default;
  // One camera for both (pulse_train: the frames are the capture camera's).
  StreamGeometry(const ImageToStage& one) : tracking(one), capture(one) {}  // NOLINT: implicit
  StreamGeometry(const ImageToStage& tracking_camera, const ImageToStage& capture_camera)
      : tracking(tracking_camera), capture(capture_camera) {}
  void validate() const;  // both
};

}  // namespace erfinv_stage
