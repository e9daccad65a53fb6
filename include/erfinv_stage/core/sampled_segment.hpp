// A move known only by its samples (the executed motion: where the carriage was, on plan time),
// as a trajectory segment: x, v and a are linear between samples. A motion fit can then take
// what the stage did, a late stretch of steps included, as its model instead of the plan.
#pragma once

#include <vector>

#include "erfinv_stage/core/trajectory.hpp"

namespace erfinv_stage {

class SampledSegment : public TrajectorySegment {
 public:
  // Throws InvalidArgument unless there are >= 2 samples, all finite, t strictly increasing and
  // x monotone (time_at relies on it).
  explicit SampledSegment(std::vector<TrajectoryState> samples);

  double t_begin() const override { return s_.front().t; }
  double t_end() const override { return s_.back().t; }
  TrajectoryState state(double t) const override;
  int direction() const override { return direction_; }
  double time_at(double x) const override;
  bool in_exposure() const override { return false; }

 private:
  std::vector<TrajectoryState> s_;
  int direction_ = 0;
};

}  // namespace erfinv_stage
