#include "erfinv_stage/motion/image_to_stage.hpp"

#include <cmath>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {
namespace {
struct Direction {
  double gx, gy, norm2;  // px per mm of carriage travel
};
Direction direction(const ImageToStage& g) {
  const double a = g.angle_deg * M_PI / 180.0;
  const double rows = g.px_per_mm_rows > 0 ? g.px_per_mm_rows : g.px_per_mm;
  const double gx = g.px_per_mm * std::cos(a), gy = rows * std::sin(a);
  return {gx, gy, gx * gx + gy * gy};
}
}  // namespace

void ImageToStage::validate() const {
  require_positive("px_per_mm", px_per_mm);
  require_non_negative("px_per_mm_rows", px_per_mm_rows);
  require_finite("motion_angle_deg", angle_deg);
}

double ImageToStage::along_track_mm(double dx, double dy) const {
  const Direction g = direction(*this);
  return (dx * g.gx + dy * g.gy) / g.norm2;
}

double ImageToStage::cross_track_px(double dx, double dy) const {
  const Direction g = direction(*this);
  return (-dx * g.gy + dy * g.gx) / std::sqrt(g.norm2);
}

void StreamGeometry::validate() const {
  tracking.validate();
  capture.validate();
}

}  // namespace erfinv_stage
