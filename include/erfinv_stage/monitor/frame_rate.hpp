// The rate of a periodic event (rviz's update loop, one rendered frame each) over a sliding
// window, and its lowest value since reset(): the Capture Monitor panel checks that its redraws
// do not starve rviz. Times are seconds on any monotonic clock. A stall counts: a gap longer
// than the window is a rate of 1 / gap.
#pragma once

#include <cmath>
#include <deque>

namespace erfinv_stage {

class FrameRateMeter {
 public:
  // Throws InvalidArgument unless window_s > 0.
  explicit FrameRateMeter(double window_s = 1.0);

  void tick(double t);
  // Events per second over the window ending at the last tick; NaN before a full window.
  double rate() const;
  // The lowest rate() seen at any tick since reset() (NaN before a full window), and the mean
  // rate since then.
  double min_rate() const { return min_; }
  double mean_rate() const;
  void reset();

 private:
  double window_;
  std::deque<double> ticks_;
  double min_ = NAN;
  double first_ = NAN, last_ = NAN;
  long count_ = 0;
};

}  // namespace erfinv_stage
