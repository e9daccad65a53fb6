// Image translation -> stage displacement.
//
// Sign: the camera rides the carriage, so the scene CONTENT moves opposite to the camera.
// angle_deg is the direction in the image (0 = +columns, 90 = +rows) in which the content moves
// when the carriage moves +x: camera_model.hpp's motion_angle_deg, also the PSF's angle_deg.
// Default 180: the camera's columns run along +x, so moving +x the content goes to -columns.
// A content displacement (dx, dy) px is then a carriage displacement
//   d = (dx cos a + dy sin a) / px_per_mm   (mm, along +x),
// and the perpendicular part (-dx sin a + dy cos a) should be ~0 (vibration, misalignment).
#pragma once

namespace erfinv_stage {

struct ImageToStage {
  double px_per_mm = 8.0;
  double angle_deg = 180.0;

  // Throws InvalidArgument unless px_per_mm > 0 and the angle is finite.
  void validate() const;
  double along_track_mm(double dx_px, double dy_px) const;  // carriage displacement, mm
  double cross_track_px(double dx_px, double dy_px) const;  // perpendicular content motion, px
};

}  // namespace erfinv_stage
