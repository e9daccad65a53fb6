#include "erfinv_stage/core/psf.hpp"
#include "psf_raster.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/residence_time.hpp"

namespace erfinv_stage {

namespace {

Psf normalised(const cv::Mat& times, double px_per_mm, double angle_deg, PsfSource source,
               int depth = CV_32F) {
  const double total = cv::sum(times)[0];
  if (!(total > 0))
    throw InvalidArgument("residence time in the PSF window", total,
                          "must be > 0 s (the window holds no time)");
  Psf p;
  times.convertTo(p.kernel, depth, 1.0 / total);
  p.px_per_mm = px_per_mm;
  p.angle_deg = angle_deg;
  p.source = source;
  return p;
}

// Linear interpolation of x at time tq within [t.front(), t.back()] (first match on ties).
double position_at(const std::vector<double>& t, const std::vector<double>& x, double tq) {
  const auto it = std::lower_bound(t.begin(), t.end(), tq);
  if (it == t.begin()) return x.front();
  const std::size_t j = static_cast<std::size_t>(it - t.begin());
  if (j >= t.size()) return x.back();
  if (t[j] == tq) return x[j];
  const double w = (tq - t[j - 1]) / (t[j] - t[j - 1]);
  return x[j - 1] + w * (x[j] - x[j - 1]);
}

}  // namespace

std::string to_string(PsfSource source) {
  switch (source) {
    case PsfSource::Expected: return "expected";
    case PsfSource::Executed: return "executed";
    case PsfSource::Measured: return "measured";
  }
  return "unknown(" + std::to_string(static_cast<int>(source)) + ")";
}

Psf psf_from_profile(const ExposureProfile& profile, double px_per_mm, double angle_deg,
                     PsfSource source) {
  return psf_from_residence_cdf([&](double y) { return profile.residence_cdf(y); },
                                profile.gamma(), px_per_mm, angle_deg, source);
}

Psf psf_from_residence_cdf(const std::function<double(double)>& cdf, double gamma,
                           double px_per_mm, double angle_deg, PsfSource source, int depth) {
  if (depth != CV_32F && depth != CV_64F)
    throw InvalidArgument("psf depth", depth, "must be CV_32F or CV_64F");
  const cv::Mat times = rasterize_line_measure(cdf, -gamma, gamma, px_per_mm, angle_deg);
  return normalised(times, px_per_mm, angle_deg, source, depth);
}

Psf psf_from_samples(const std::vector<double>& t, const std::vector<double>& x, double t_begin,
                     double t_end, double x_eps, double px_per_mm, double angle_deg,
                     PsfSource source) {
  validate_samples(t, x);
  require_finite("t_begin", t_begin);
  require_finite("t_end", t_end);
  require_finite("x_eps", x_eps);
  if (t_begin < t.front())
    throw InvalidArgument("t_begin", t_begin,
                          "must be >= the first sample time " + number(t.front()) + " s", t.front());
  if (t_end > t.back())
    throw InvalidArgument("t_end", t_end,
                          "must be <= the last sample time " + number(t.back()) + " s", t.back());
  if (!(t_end > t_begin))
    throw InvalidArgument("t_end", t_end, "must be > t_begin = " + number(t_begin) + " s", t_begin);
  // The samples inside the exposure, with interpolated end points, relative to x_eps.
  std::vector<double> ts{t_begin}, ys{position_at(t, x, t_begin) - x_eps};
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] > t_begin && t[i] < t_end) ts.push_back(t[i]), ys.push_back(x[i] - x_eps);
  ts.push_back(t_end);
  ys.push_back(position_at(t, x, t_end) - x_eps);
  const ResidenceCdf cdf(ts, ys);
  const cv::Mat times = rasterize_line_measure([&](double y) { return cdf(y); }, cdf.x_min(),
                                               cdf.x_max(), px_per_mm, angle_deg);
  return normalised(times, px_per_mm, angle_deg, source);
}

Psf psf_from_samples(const std::vector<TrajectoryState>& samples, double t_begin, double t_end,
                     double x_eps, double px_per_mm, double angle_deg, PsfSource source) {
  std::vector<double> t, x;
  t.reserve(samples.size());
  x.reserve(samples.size());
  for (const TrajectoryState& s : samples) {
    t.push_back(s.t);
    x.push_back(s.x);
  }
  return psf_from_samples(t, x, t_begin, t_end, x_eps, px_per_mm, angle_deg, source);
}

double psf_tap_sum(const cv::Mat& kernel) {
  if (kernel.empty()) throw InvalidArgument("psf kernel size", 0, "must be non-empty");
  if (kernel.channels() != 1)
    throw InvalidArgument("psf kernel type", kernel.type(), "must be single-channel");
  cv::Mat k;
  kernel.convertTo(k, CV_64F);
  double sum = 0;
  for (int r = 0; r < k.rows; ++r)
    for (int c = 0; c < k.cols; ++c) {
      const double v = k.at<double>(r, c);
      const std::string where =
          "psf kernel(" + std::to_string(r) + ", " + std::to_string(c) + ")";
      require_finite(where, v);
      if (v < 0) throw InvalidArgument(where, v, "must be >= 0");
      sum += v;
    }
  return sum;
}

void validate_psf(const cv::Mat& kernel, double tolerance) {
  require_positive("psf tolerance", tolerance);
  if (!kernel.empty() && kernel.depth() != CV_32F && kernel.depth() != CV_64F)
    throw InvalidArgument("psf kernel type", kernel.type(),
                          "must be single-channel CV_32F or CV_64F");
  const double sum = psf_tap_sum(kernel);
  if (std::fabs(sum - 1) > tolerance)
    throw InvalidArgument("psf kernel sum", sum, "must be 1 within " + number(tolerance), 1.0);
}

}  // namespace erfinv_stage
