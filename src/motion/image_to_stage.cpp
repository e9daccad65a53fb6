#include "erfinv_stage/motion/image_to_stage.hpp"

#include <cmath>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

void ImageToStage::validate() const {
  require_positive("px_per_mm", px_per_mm);
  require_finite("motion_angle_deg", angle_deg);
}

double ImageToStage::along_track_mm(double dx, double dy) const {
  const double a = angle_deg * M_PI / 180.0;
  return (dx * std::cos(a) + dy * std::sin(a)) / px_per_mm;
}

double ImageToStage::cross_track_px(double dx, double dy) const {
  const double a = angle_deg * M_PI / 180.0;
  return -dx * std::sin(a) + dy * std::cos(a);
}

}  // namespace erfinv_stage
