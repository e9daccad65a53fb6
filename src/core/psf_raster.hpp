// The rasteriser behind psf_from_profile() and psf_from_samples() (internal to core).
#pragma once

#include <opencv2/core.hpp>

#include <functional>

namespace erfinv_stage {

// The rasteriser behind both: `cdf(y)` is the time spent at positions <= y (mm from x_eps),
// 0 below y_lo, its total at y_hi. Returns the CV_64F kernel of residence times (not
// normalised); rows x cols are odd and just cover [y_lo, y_hi] along the direction.
cv::Mat rasterize_line_measure(const std::function<double(double)>& cdf, double y_lo, double y_hi,
                               double px_per_mm, double angle_deg);

}  // namespace erfinv_stage
