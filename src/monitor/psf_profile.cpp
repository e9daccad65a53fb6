#include "erfinv_stage/monitor/psf_profile.hpp"

#include <cmath>
#include <map>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

Curve psf_axis_profile(const Psf& psf) {
  const cv::Mat& k = psf.kernel;
  if (k.empty()) throw InvalidArgument("psf kernel size", 0, "must be non-empty");
  if (k.cols % 2 == 0 || k.rows % 2 == 0)
    throw InvalidArgument("psf kernel width", k.cols % 2 == 0 ? k.cols : k.rows,
                          "width and height must be odd (a centre pixel)");
  require_finite("psf angle_deg", psf.angle_deg);
  cv::Mat k64;
  k.convertTo(k64, CV_64F);
  const double a = psf.angle_deg * M_PI / 180.0;
  double ca = std::cos(a), sa = std::sin(a);
  // Exact axes stay exact (cos 90 deg is 6e-17, not 0).
  if (std::fabs(ca) < 1e-12) ca = 0;
  if (std::fabs(sa) < 1e-12) sa = 0;
  const int cc = k.cols / 2, rc = k.rows / 2;
  std::map<long, double> bins;
  for (int r = 0; r < k.rows; ++r) {
    for (int c = 0; c < k.cols; ++c) {
      const double w = k64.at<double>(r, c);
      if (w == 0) continue;
      const double u = (c - cc) * ca + (r - rc) * sa;
      const double lo = std::floor(u);
      const double f = u - lo;
      bins[static_cast<long>(lo)] += w * (1 - f);
      if (f > 0) bins[static_cast<long>(lo) + 1] += w * f;
    }
  }
  Curve out;
  if (bins.empty()) return out;
  for (long b = bins.begin()->first; b <= bins.rbegin()->first; ++b) {
    out.x.push_back(static_cast<double>(b));
    const auto it = bins.find(b);
    out.y.push_back(it == bins.end() ? 0.0 : it->second);
  }
  return out;
}

}  // namespace erfinv_stage
