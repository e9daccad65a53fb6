#include "erfinv_stage/imaging/camera_model.hpp"

#include <cfloat>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/resource_limits.hpp"
#include "quantize_row.hpp"

namespace erfinv_stage {

double px_per_mm(double focal_length_px, double working_distance_mm) {
  require_positive("focal_length_px", focal_length_px);
  require_positive("working_distance_mm", working_distance_mm);
  return focal_length_px / working_distance_mm;
}

double CameraModel::px_per_mm() const {
  return erfinv_stage::px_per_mm(focal_length_px, working_distance_mm);
}

double CameraModel::px_per_mm_rows() const { return erfinv_stage::px_per_mm(fy(), working_distance_mm); }

cv::Point2d CameraModel::principal_point() const {
  return {std::isnan(principal_x) ? (sensor_width - 1) / 2.0 : principal_x,
          std::isnan(principal_y) ? (sensor_height - 1) / 2.0 : principal_y};
}

cv::Rect CameraModel::effective_roi() const {
  return roi.empty() ? cv::Rect(0, 0, sensor_width, sensor_height) : roi;
}

cv::Point2d CameraModel::image_motion_direction() const {
  const double a = motion_angle_deg * M_PI / 180.0;
  // Exact axes for the common angles, so that a 0/180 degree motion has no row component.
  double c = std::cos(a), s = std::sin(a);
  if (std::abs(c) < 1e-12) c = 0;
  if (std::abs(s) < 1e-12) s = 0;
  return {c, s};
}

void CameraModel::validate() const {
  px_per_mm();
  require_non_negative("focal_length_y_px", focal_length_y_px);
  if (!std::isnan(principal_x)) require_in_range("principal_x", principal_x, 0.0, double(sensor_width));
  if (!std::isnan(principal_y)) require_in_range("principal_y", principal_y, 0.0, double(sensor_height));
  require_in_range("sensor_width", sensor_width, 1, limits::kImageSide);
  require_in_range("sensor_height", sensor_height, 1, limits::kImageSide);
  require_within_cap("sensor pixels", double(sensor_width) * sensor_height, limits::kImagePixels,
                     "a smaller sensor or ROI");
  require_finite("motion_angle_deg", motion_angle_deg);
  max_digital_number(bit_depth);
  if (!roi.empty()) {
    require_in_range("roi.x", roi.x, 0, sensor_width - 1);
    require_in_range("roi.y", roi.y, 0, sensor_height - 1);
    require_in_range("roi.width", roi.width, 1, sensor_width - roi.x);
    require_in_range("roi.height", roi.height, 1, sensor_height - roi.y);
  } else if (roi.width != 0 || roi.height != 0) {
    throw InvalidArgument("roi.width", roi.width,
                          "must be > 0 with roi.height > 0 (or both 0 for the full sensor)");
  }
}

int max_digital_number(int bit_depth) {
  if (bit_depth != 8 && bit_depth != 12 && bit_depth != 16)
    throw InvalidArgument("bit_depth", bit_depth, "must be 8, 12 or 16");
  return (1 << bit_depth) - 1;
}

cv::Mat quantize(const cv::Mat& image, int bit_depth) {
  cv::Mat out;
  quantize(image, bit_depth, out);
  return out;
}

void quantize(const cv::Mat& image, int bit_depth, cv::Mat& out) {
  const double levels = max_digital_number(bit_depth);
  if (image.empty()) throw InvalidArgument("image size", 0, "must not be empty");
  if (image.type() != CV_32FC1)
    throw InvalidArgument("image type", image.type(), "must be CV_32FC1 (" + number(CV_32FC1) + ")");
  if (!cv::checkRange(image, true, nullptr, -DBL_MAX, DBL_MAX) &&  // only then look for a NaN
      cv::countNonZero(image != image) > 0)
    throw InvalidArgument("image pixel", NAN, "must not be NaN");
  out.create(image.size(), CV_32FC1);
  // Saturation and clipping (inf included), then the nearest level: one pass, in place allowed.
  cv::parallel_for_(cv::Range(0, image.rows), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) quantize_row(image.ptr<float>(r), out.ptr<float>(r), image.cols, levels);
  });
}

}  // namespace erfinv_stage
