// resample_motion (executed_motion.hpp) fed a piece at a time, while the move still plays: the
// stage driver's ~ground_truth_slice and ~exposed_executed. Every sample it calls ready is
// final, bit for bit the sample resample_motion gives over the whole motion at the move's end
// (resample_motion is this class fed at once), so that the pieces join up to the final one.
//  - a grid time t_first + i dt is final once a motion sample after it is in (the join between
//    the samples around it is then known);
//  - v and a (finite_difference of x and of v: central inside) need the two grid samples after
//    it, so ready() lags the known grid (known()) by two samples until finish(). The slices
//    (next_positions) carry t and x only, as soon as they are known: the mock camera needs no
//    more, and two samples are 2 ms at the mock's 1 ms grid.
// Cost per add: the new samples; memory: the grid (t, x) and the motion not yet passed.
#pragma once

#include <cstddef>
#include <vector>

#include "erfinv_stage/core/trajectory.hpp"
#include "erfinv_stage/timing/drive_backend.hpp"
#include "erfinv_stage/timing/plan_clock.hpp"

namespace erfinv_stage {

class MotionResampler {
 public:
  // Throws InvalidArgument unless dt > 0.
  MotionResampler(const PlanClock& clock, double dt);

  // More motion, in the order it was recorded.
  void add(const MotionSample* samples, std::size_t n);
  void add(const std::vector<MotionSample>& samples) { add(samples.data(), samples.size()); }
  // No more motion: the grid on to max(the last sample, t_end), the end exactly once. Throws
  // InvalidArgument when no motion came or t_end is not finite. Nothing may be added after it.
  void finish(double t_end);
  bool finished() const { return finished_; }

  std::size_t motion_samples() const { return added_; }
  // Grid samples whose t and x are final (v and a of the last two may still change).
  std::size_t known() const { return t_.size(); }
  // Grid samples whose t, x, v and a are final (<= known()).
  std::size_t ready() const;
  // Plan time of the last ready sample (-infinity when none is).
  double ready_until() const;
  // Samples [begin, end) (end <= ready()) with v and a.
  std::vector<TrajectoryState> states(std::size_t begin, std::size_t end) const;

  // The next slice of positions: t and x of samples [k - 1, known()) where k is the end of the
  // last slice (the first sample repeats the last one of the previous slice; the first slice
  // starts at 0). Empty when the grid did not grow since.
  struct Positions {
    std::vector<double> t, x;
  };
  Positions next_positions();
  std::size_t sliced() const { return sliced_; }  // samples handed out by next_positions()

 private:
  double time_of(std::size_t j) const;  // plan time of motion_[j - motion_offset_]
  // Takes the grid as far as the motion decides it (to t_last, all of it, when finishing).
  void extend(bool finishing, double t_last, std::size_t n_dt);

  PlanClock clock_;
  double dt_;
  std::vector<MotionSample> motion_;  // from index motion_offset_ of everything added
  std::size_t motion_offset_ = 0, added_ = 0;
  std::size_t j_ = 0;                 // resample_motion's cursor into the motion (absolute)
  double t_first_ = 0;
  std::vector<double> t_, x_;         // the grid so far
  bool done_grid_ = false;            // the grid reached its end (finish)
  bool finished_ = false;
  std::size_t sliced_ = 0;
};

}  // namespace erfinv_stage
