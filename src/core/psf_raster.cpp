#include <algorithm>
#include <cmath>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/core/resource_limits.hpp"
#include "psf_raster.hpp"

namespace erfinv_stage {

namespace {

// cos and sin of an angle in degrees, exact at multiples of 90 so that 0 / 90 / 180 / 270 give
// pure row or column kernels.
void direction(double angle_deg, double& c, double& s) {
  double a = std::fmod(angle_deg, 360.0);
  if (a < 0) a += 360.0;
  if (a == 0) c = 1, s = 0;
  else if (a == 90) c = 0, s = 1;
  else if (a == 180) c = -1, s = 0;
  else if (a == 270) c = 0, s = -1;
  else {
    const double r = a * M_PI / 180.0;
    c = std::cos(r);
    s = std::sin(r);
  }
}

// Half size (pixels from the centre) that covers an extent of `half_px` pixels; a hair of
// tolerance so that rounding of an exactly fitting extent does not add a pixel.
int half_size(double half_px) {
  return std::max(0, static_cast<int>(std::ceil(half_px - 0.5 - 1e-9)));
}

// Parameters y in (y_lo, y_hi) at which centre + y * step crosses a pixel edge k + 1/2.
void crossings(double centre, double step, double y_lo, double y_hi, std::vector<double>& out) {
  if (step == 0) return;
  const double p0 = centre + y_lo * step, p1 = centre + y_hi * step;
  const double lo = std::min(p0, p1), hi = std::max(p0, p1);
  for (double e = std::ceil(lo - 0.5) + 0.5; e < hi; e += 1.0) {
    const double y = (e - centre) / step;
    if (y > y_lo && y < y_hi) out.push_back(y);
  }
}

}  // namespace

cv::Mat rasterize_line_measure(const std::function<double(double)>& cdf, double y_lo, double y_hi,
                               double px_per_mm, double angle_deg) {
  require_positive("px_per_mm", px_per_mm);
  require_finite("angle_deg", angle_deg);
  require_finite("y_lo", y_lo);
  require_finite("y_hi", y_hi);
  if (!(y_hi >= y_lo))
    throw InvalidArgument("y_hi", y_hi, "must be >= y_lo = " + number(y_lo) + " mm", y_lo);
  double c, s;
  direction(angle_deg, c, s);
  const double reach = std::max(std::fabs(y_lo), std::fabs(y_hi)) * px_per_mm;
  // Before any int cast or allocation: the kernel's size, and the crossings kept per pixel.
  require_within_cap("PSF taps",
                     (2 * std::ceil(reach * std::fabs(c)) + 1) * (2 * std::ceil(reach * std::fabs(s)) + 1),
                     limits::kPsfTaps, "lower px_per_mm or the window's length");
  const int hx = half_size(reach * std::fabs(c)), hy = half_size(reach * std::fabs(s));
  cv::Mat k = cv::Mat::zeros(2 * hy + 1, 2 * hx + 1, CV_64F);
  // Pixel (row, col) covers [col - 1/2, col + 1/2] x [row - 1/2, row + 1/2]; y = 0 is (hy, hx).
  const double step_x = c * px_per_mm, step_y = s * px_per_mm;
  std::vector<double> cuts{y_lo, y_hi};
  crossings(hx, step_x, y_lo, y_hi, cuts);
  crossings(hy, step_y, y_lo, y_hi, cuts);
  std::sort(cuts.begin(), cuts.end());
  double below = 0;  // cdf at the previous cut; 0 at y_lo, so a Dirac at y_lo is kept
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double upper = cdf(cuts[i + 1]);
    const double mass = upper - below;
    below = upper;
    if (mass == 0) continue;
    const double mid = 0.5 * (cuts[i] + cuts[i + 1]);
    const int col = std::clamp(static_cast<int>(std::lround(hx + mid * step_x)), 0, 2 * hx);
    const int row = std::clamp(static_cast<int>(std::lround(hy + mid * step_y)), 0, 2 * hy);
    k.at<double>(row, col) += mass;
  }
  return k;
}

}  // namespace erfinv_stage
