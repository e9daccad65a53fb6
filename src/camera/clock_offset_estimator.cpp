#include "erfinv_stage/camera/clock_offset_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

ClockOffsetEstimator::ClockOffsetEstimator(std::size_t window, double reset_threshold_s,
                                           double min_rate_span_s)
    : window_(window), reset_threshold_s_(reset_threshold_s), min_rate_span_s_(min_rate_span_s) {
  require_at_least("offset window", static_cast<double>(window), 2);
  require_positive("offset reset threshold", reset_threshold_s);
  require_positive("offset minimum rate span", min_rate_span_s);
}

void ClockOffsetEstimator::reset() {
  if (!samples_.empty()) ++resets_;
  samples_.clear();
  intercept_ = rate_ = residual_rms_ = residual_max_ = 0;
}

double ClockOffsetEstimator::predicted_diff_s(std::int64_t camera_ns) const {
  const double x = static_cast<double>(camera_ns - origin_camera_ns_) * 1e-9;
  return static_cast<double>(origin_diff_ns_) * 1e-9 + intercept_ + rate_ * x;
}

void ClockOffsetEstimator::add(std::int64_t camera_ns, std::int64_t host_ns) {
  const std::int64_t diff_ns = host_ns - camera_ns;
  if (!samples_.empty()) {
    const double jump = static_cast<double>(diff_ns) * 1e-9 - predicted_diff_s(camera_ns);
    const bool backwards = camera_ns < samples_.back().camera_ns;
    if (std::fabs(jump) > reset_threshold_s_ || backwards) reset();
  }
  if (samples_.empty()) {
    origin_camera_ns_ = camera_ns;
    origin_diff_ns_ = diff_ns;
  }
  samples_.push_back({camera_ns, host_ns});
  while (samples_.size() > window_) samples_.pop_front();
  fit();
}

void ClockOffsetEstimator::fit() {
  const double n = static_cast<double>(samples_.size());
  double sx = 0, sy = 0;
  for (const Sample& s : samples_) {
    sx += static_cast<double>(s.camera_ns - origin_camera_ns_) * 1e-9;
    sy += static_cast<double>((s.host_ns - s.camera_ns) - origin_diff_ns_) * 1e-9;
  }
  const double mx = sx / n, my = sy / n;
  double sxx = 0, sxy = 0;
  for (const Sample& s : samples_) {
    const double x = static_cast<double>(s.camera_ns - origin_camera_ns_) * 1e-9 - mx;
    const double y = static_cast<double>((s.host_ns - s.camera_ns) - origin_diff_ns_) * 1e-9 - my;
    sxx += x * x;
    sxy += x * y;
  }
  const double span =
      static_cast<double>(samples_.back().camera_ns - samples_.front().camera_ns) * 1e-9;
  rate_ = (span >= min_rate_span_s_ && sxx > 0) ? sxy / sxx : 0.0;
  intercept_ = my - rate_ * mx;
  double ss = 0, worst = 0;
  for (const Sample& s : samples_) {
    const double r = static_cast<double>(s.host_ns - s.camera_ns) * 1e-9 - predicted_diff_s(s.camera_ns);
    ss += r * r;
    worst = std::max(worst, std::fabs(r));
  }
  residual_rms_ = std::sqrt(ss / n);
  residual_max_ = worst;
}

double ClockOffsetEstimator::offset_s() const {
  if (samples_.empty()) return NAN;
  return predicted_diff_s(samples_.back().camera_ns);
}

std::int64_t ClockOffsetEstimator::to_host(std::int64_t camera_ns) const {
  if (samples_.empty()) throw std::logic_error("ClockOffsetEstimator::to_host before any sample");
  const double x = static_cast<double>(camera_ns - origin_camera_ns_) * 1e-9;
  const double rel = intercept_ + rate_ * x;  // small: relative to the origin's offset
  return camera_ns + origin_diff_ns_ + static_cast<std::int64_t>(std::llround(rel * 1e9));
}

}  // namespace erfinv_stage
