#include "erfinv_stage/monitor/frame_rate.hpp"

#include <algorithm>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

FrameRateMeter::FrameRateMeter(double window_s) : window_(window_s) {
  require_positive("frame rate window_s", window_s);
}

void FrameRateMeter::tick(double t) {
  // A stall: the ticks of the window before it are gone, the rate over the gap is 1 / gap.
  if (!ticks_.empty() && t - ticks_.back() >= window_) {
    const double stalled = 1.0 / (t - ticks_.back());
    min_ = std::isfinite(min_) ? std::min(min_, stalled) : stalled;
  }
  ticks_.push_back(t);
  while (ticks_.size() > 1 && ticks_.front() <= t - window_) ticks_.pop_front();
  if (!std::isfinite(first_)) first_ = t;
  last_ = t;
  ++count_;
  const double r = rate();
  if (std::isfinite(r)) min_ = std::isfinite(min_) ? std::min(min_, r) : r;
}

double FrameRateMeter::rate() const {
  if (count_ < 2 || last_ - first_ < window_) return NAN;
  return static_cast<double>(ticks_.size()) / window_;
}

double FrameRateMeter::mean_rate() const {
  if (count_ < 2 || !(last_ > first_)) return NAN;
  return static_cast<double>(count_ - 1) / (last_ - first_);
}

void FrameRateMeter::reset() {
  ticks_.clear();
  min_ = first_ = last_ = NAN;
  count_ = 0;
}

}  // namespace erfinv_stage
